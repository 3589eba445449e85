#pragma once
// The messages of a decomposed powder (docs/scaling.md): particles that cross into another rank's box move
// there (migration) with the contact histories of their pairs and walls, and particles within the interaction
// range of another rank's box are copied there (ghosts).
//
// Each pair is evaluated on exactly one rank: the one owning its lower id (Newton's third law across ranks,
// as LAMMPS's `newton on`). That rank also holds the pair's history, and the force on its ghost partner goes
// back to the partner's owner (DistributedDem). At a migration the pair's history therefore goes to the new
// owner of its lower id, so that no history is lost or doubled.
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
/// histories, and each pair record to the new owner of its lower id (see above). `contacts` is this rank's
/// contact state (DemSystem::contact_state, keyed by ids). Afterwards `owned` holds the particles kept, in
/// their order, then those received, by sending rank and in the sender's order; `contacts.pairs` every record
/// whose lower id is owned here, sorted by (id_lower, id_upper); `contacts.walls` every wall record of a
/// particle owned here, sorted by (wall, id); `contacts.bodies` the forces of the owned particles, in their
/// order (a caller adds its ghosts' before DemSystem::restore_contact_state). The clock is left as it is.
/// Throws if a record's particle (the lower id of a pair) is not owned here.
void migrate(const Communicator& comm, const Decomposition& decomposition, ParticleStore& owned,
             ContactState& contacts);

/// This rank's ghosts and where they come from and go.
struct GhostLayer {
  /// A copy of every particle another rank owns whose position lies within the halo of this rank's box, by
  /// owning rank and in its order.
  ParticleStore particles;
  /// Per ghost, the rank that owns it.
  std::vector<int> owner;
  /// Per rank, the owned particles (indices into the owned store) sent there as ghosts, in the order sent.
  std::vector<std::vector<Index>> sent;
};

/// Exchanges the ghosts. The halo must be at least the largest distance at which two particles interact
/// before the next exchange (2 r_max + adhesion distance + skin).
GhostLayer exchange_ghosts(const Communicator& comm, const Decomposition& decomposition,
                           const ParticleStore& owned, double halo);

/// A counting function for Decomposition::balanced_slabs and balanced_bisection: every rank counts its own
/// `positions`, and the counts are summed over the ranks.
CountBelow counting_over_ranks(const Communicator& comm, const std::vector<Vec3>& positions);

}  // namespace pdamp::dem
