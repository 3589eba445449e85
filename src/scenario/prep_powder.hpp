#pragma once
// The powder as the packing preparation sees it (docs/prepare.md; docs/scaling.md, "pdamp prepare on
// ranks"): the protocol steps it, changes its law, walls and particles between steps, and asks it questions
// about the whole powder. Two implementations: one engine (EnginePowder, a DemSystem), and the powder
// decomposed over the ranks (RankPowder, a DistributedDem), whose answers are this rank's sums, maxima and
// counts reduced over the ranks in rank order, so that every rank takes the same decision at the same step.
//
// The protocol runs whole on every rank: each draws the same random numbers and makes the same particles;
// the powder keeps only its share. The questions are named for what they compute, not for the store they
// would read, so that none needs the whole powder on one process except `gathered()` (the packing's file).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/archive.hpp"
#include "core/communicator.hpp"
#include "core/vec3.hpp"
#include "dem/dem_system.hpp"
#include "dem/distributed_system.hpp"
#include "scenario/observer.hpp"

namespace pdamp::scenario {

/// The particle-particle contacts of the neighbour lists: the largest overlap and the touching pairs.
struct PairContacts {
  double max_overlap = 0.0;
  std::size_t n_touching = 0;
};

/// The highest top (z + r) of the particles that have landed (|v|^2 below a bound) and of those still
/// falling: the rain's test for the next layer.
struct RainTops {
  double landed = 0.0, falling = 0.0;
};

/// A particle's height, for the closing's choice of the lowest particles by centre.
struct ParticleHeight {
  double z = 0.0, radius = 0.0;
  std::uint64_t id = 0;
};

class PrepPowder {
 public:
  virtual ~PrepPowder() = default;
  /// A deep copy: the branch of the bed that becomes one target's packing.
  virtual std::unique_ptr<PrepPowder> clone() const = 0;

  /// One step in two halves; between them the thermostat may add forces (add_flow_drag).
  virtual void begin_step() = 0;
  virtual void finish_step() = 0;

  virtual double time() const = 0;
  virtual std::int64_t step_count() const = 0;
  virtual const dem::DemParams& params() const = 0;
  virtual const std::vector<dem::PlaneWall>& walls() const = 0;
  /// The force of the whole powder on wall w [N].
  virtual Vec3 wall_force(std::size_t w) const = 0;
  /// The largest overlap, particle pairs and walls [m].
  virtual double max_overlap() const = 0;
  virtual dem::ContactCensus contact_census() const = 0;
  virtual PairContacts pair_contacts() const = 0;

  // Whole-powder quantities.
  virtual std::size_t n_particles() const = 0;
  virtual double mass() const = 0;
  /// Translational kinetic energy [J] (the spin left out: docs/prepare.md, "At rest").
  virtual double kinetic_energy() const = 0;
  /// The highest particle top, z + r [m] (0 for no particles).
  virtual double highest_top() const = 0;
  virtual RainTops rain_tops(double landed_speed2) const = 0;
  /// The particles' volume inside the box [lo, hi] / its volume (packing_density_in_box).
  virtual double density_in_box(const Vec3& lo, const Vec3& hi) const = 0;
  /// The volume of the particles whose centres lie below z [m^3].
  virtual double volume_below(double z) const = 0;
  /// The packing density of n_slices equal slices from the floor to `height` over the cross-section `area`.
  virtual std::vector<double> density_profile(double area, double height, int n_slices) const = 0;
  /// bed_surface_height over the cross-section [0, size_x] x [0, size_y] in columns of width `cell`.
  virtual double surface_height(double size_x, double size_y, double cell) const = 0;
  /// Every particle's height, in no particular order, on every rank.
  virtual std::vector<ParticleHeight> heights() const = 0;
  /// Every particle, sorted by id, on every rank.
  virtual std::vector<dem::ParticleRecord> gathered() const = 0;

  // The gas fill's thermostat: the flow u(x) = rate (x - centre).
  /// Sum over the particles of |v - u(x)|^2 [m^2/s^2].
  virtual double flow_fluctuation(double rate, const Vec3& centre) const = 0;
  /// Adds the drag -m drag (v - u(x)) to every particle, between begin_step() and finish_step().
  virtual void add_flow_drag(double drag, double rate, const Vec3& centre) = 0;

  // Changes between steps (DemSystem's operations of the same names).
  virtual void set_wall_motion(std::size_t w, dem::WallMotion motion) = 0;
  virtual void set_gravity(const Vec3& gravity) = 0;
  /// DemSystem::scale_rotational_inertia.
  virtual void scale_rotational_inertia(double factor) = 0;
  virtual void set_contact_law(const dem::ContactLaw& law) = 0;
  virtual void set_stiffness(double normal_stiffness, double tangential_stiffness, double dt) = 0;
  /// Every rank passes the whole list.
  virtual void add_particles(const std::vector<dem::ParticleInit>& particles) = 0;
  virtual void remove_particles(const std::vector<std::uint64_t>& ids) = 0;

  /// The bed cache's file (docs/prepare.md, "The bed cache"): the particles and their contact state.
  virtual void save_bed(const std::string& path, const std::string& key) const = 0;
  /// This rank's state (core/archive.hpp): a checkpoint's engine.
  virtual void write_state(ArchiveWriter& a) = 0;

  // What an observer writes (a snapshot of a phase): this rank's particles and their touching contacts.
  virtual int rank() const = 0;
  virtual int n_ranks() const = 0;
  virtual dem::ParticleStore local_particles() const = 0;
  /// Collective on ranks.
  virtual std::vector<int> local_contact_counts() const = 0;
};

/// Makes the preparation's powders: from particles, from the bed cache, or from a checkpoint.
class PrepPowderMaker {
 public:
  virtual ~PrepPowderMaker() = default;
  /// `particles`: the whole powder (every rank passes all of it; each keeps its share).
  virtual std::unique_ptr<PrepPowder> make(const dem::DemParams& params, dem::ParticleStore particles,
                                           std::vector<dem::PlaneWall> walls) const = 0;
  /// The same, with the contact state of a saved bed (the particles in the order it was saved).
  virtual std::unique_ptr<PrepPowder> make_restored(const dem::DemParams& params,
                                                    dem::ParticleStore particles,
                                                    std::vector<dem::PlaneWall> walls,
                                                    const dem::ContactState& contacts) const = 0;
  /// The powder write_state wrote, with these params and walls.
  virtual std::unique_ptr<PrepPowder> read(ArchiveReader& a, const dem::DemParams& params,
                                           std::vector<dem::PlaneWall> walls) const = 0;
  /// Whether `value` holds on every rank (collective on ranks).
  virtual bool on_every_rank(bool value) const { return value; }
};

/// One engine: the protocol as it ran before the ranks, to the last bit.
class EnginePowderMaker final : public PrepPowderMaker {
 public:
  std::unique_ptr<PrepPowder> make(const dem::DemParams& params, dem::ParticleStore particles,
                                   std::vector<dem::PlaneWall> walls) const override;
  std::unique_ptr<PrepPowder> make_restored(const dem::DemParams& params, dem::ParticleStore particles,
                                            std::vector<dem::PlaneWall> walls,
                                            const dem::ContactState& contacts) const override;
  std::unique_ptr<PrepPowder> read(ArchiveReader& a, const dem::DemParams& params,
                                   std::vector<dem::PlaneWall> walls) const override;
};

/// The powder decomposed over the ranks of `comm`.
class RankPowderMaker final : public PrepPowderMaker {
 public:
  RankPowderMaker(const Communicator& comm, const dem::DecompositionParams& decomposition)
      : comm_(comm), decomposition_(decomposition) {}
  std::unique_ptr<PrepPowder> make(const dem::DemParams& params, dem::ParticleStore particles,
                                   std::vector<dem::PlaneWall> walls) const override;
  std::unique_ptr<PrepPowder> make_restored(const dem::DemParams& params, dem::ParticleStore particles,
                                            std::vector<dem::PlaneWall> walls,
                                            const dem::ContactState& contacts) const override;
  std::unique_ptr<PrepPowder> read(ArchiveReader& a, const dem::DemParams& params,
                                   std::vector<dem::PlaneWall> walls) const override;
  bool on_every_rank(bool value) const override { return !comm_.any(!value); }

 private:
  Communicator comm_;
  dem::DecompositionParams decomposition_;
};

/// The engine of an EnginePowder (tests), or null for another powder.
const dem::DemSystem* engine_of(const PrepPowder& powder);

}  // namespace pdamp::scenario
