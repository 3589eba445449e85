#pragma once
// The messages of a decomposed powder (docs/scaling.md): particles that cross into another rank's box move
// there (migration) with the contact histories of their pairs and walls, and particles within the interaction
// range of another rank's box are copied there (ghosts).
//
// The contact histories follow LAMMPS's granular scheme without Newton's third law across ranks: a pair whose
// particles two ranks own is evaluated on both, each from its own copy of the pair's history. Both copies see
// the same positions and velocities and so stay equal to the bit, and no force travels back. A rank therefore
// holds the history of every active pair with at least one particle it owns, once. At a migration the owner
// of a pair's lower id sends the pair to the new owners of both particles; the upper id's owner drops its
// copy, so that no history is lost or doubled.
#include <cstdint>
#include <vector>

#include "core/communicator.hpp"
#include "core/vec3.hpp"
#include "dem/decomposition.hpp"
#include "dem/dem_system.hpp"
#include "dem/particles.hpp"

namespace pdamp::dem {

/// One particle's every array entry, as it travels between ranks.
struct ParticleRecord {
  std::uint64_t id = 0;
  Vec3 position, velocity, angular_velocity, force, torque;
  double radius = 0.0, mass = 0.0, inverse_mass = 0.0, inverse_inertia = 0.0;
  std::uint8_t kinematic = 0;
};

/// A pair's contact history as it travels: the lower id first, the history as seen from its particle.
using PairRecord = ContactState::Pair;
/// A particle's contact history with a plane wall, which travels with the particle.
using WallRecord = ContactState::Wall;

ParticleRecord particle_record(const ParticleStore& particles, Index i);
/// Appends the record's particle as it is (mass and inverses included, not recomputed from a density).
void append_particle(ParticleStore& particles, const ParticleRecord& record);

/// Sends each owned particle whose position `decomposition` gives to another rank there, with its wall
/// histories, and each pair record to the new owners of its particles (see above). `ghosts` are this rank's
/// current ghosts, whose positions tell where a pair's other particle goes. `contacts` is this rank's contact
/// state (DemSystem::contact_state, keyed by ids). Afterwards `owned` holds the particles kept, in their
/// order, then those received, by sending rank and in the sender's order; `contacts.pairs` every record with
/// a particle owned here, sorted by (id_lower, id_upper); `contacts.walls` every wall record of a particle
/// owned here, sorted by (wall, id); `contacts.bodies` the forces of the owned particles, in their order (a
/// caller adds its ghosts' before DemSystem::restore_contact_state). The clock is left as it is. Throws if a
/// record has no particle owned here, or a pair's other particle is neither owned nor a ghost (beyond the
/// halo: the halo is too thin for the contacts).
void migrate(const Communicator& comm, const Decomposition& decomposition, ParticleStore& owned,
             const ParticleStore& ghosts, ContactState& contacts);

/// This rank's ghosts: a copy of every particle another rank owns whose position lies within `halo` of this
/// rank's box, by owning rank and in its order. The halo must be at least the largest distance at which two
/// particles interact before the next exchange (2 r_max + adhesion range + skin).
ParticleStore exchange_ghosts(const Communicator& comm, const Decomposition& decomposition,
                              const ParticleStore& owned, double halo);

/// A counting function for Decomposition::balanced_slabs and balanced_bisection: every rank counts its own
/// `positions`, and the counts are summed over the ranks.
CountBelow counting_over_ranks(const Communicator& comm, const std::vector<Vec3>& positions);

}  // namespace pdamp::dem
