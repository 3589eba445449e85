#pragma once
// The powder on several MPI ranks (docs/scaling.md): each rank steps a DemSystem over the particles it owns
// and the ghosts within the halo of its box.
//
// A step: the half kick and drift on every rank (ghosts included: they move exactly as their owners, since
// they start each step with the same position, velocity and force); if any rank's neighbour list is stale,
// every rank migrates, re-balances if needed, exchanges the ghosts and rebuilds its engine; the forces (each
// pair on the rank owning its lower id); the ghosts' forces sent back and added to their owners' in rank
// order; the owners' totals sent to the ghosts; the second half kick. Two messages per neighbouring rank per
// step, point to point (Communicator::exchange_known): only neighbours exchange, and no counts travel.
#include <functional>
#include <memory>
#include <vector>

#include "core/archive.hpp"
#include "core/communicator.hpp"
#include "dem/decomposition.hpp"
#include "dem/dem_system.hpp"
#include "dem/particle_exchange.hpp"

namespace pdamp::dem {

struct DecompositionParams {
  Decomposition::Layout layout = Decomposition::Layout::kSlabs;
  int axis = 2;  ///< the slabs' axis
  /// A list rebuild re-balances when the largest share exceeds the mean by more than this fraction.
  double rebalance_imbalance = 0.1;
};

class DistributedDem;

/// Told of every redistribution (the coupled damper moves its particle-face contacts with their particles):
/// before() while the engine still holds the particles where they were when the step's drift left them,
/// after() once the new engine holds the migrated particles and their ghosts. Both are called on every rank.
class RedistributionListener {
 public:
  virtual ~RedistributionListener() = default;
  virtual void before_redistribution(const DistributedDem& powder) = 0;
  virtual void after_redistribution(const DistributedDem& powder) = 0;
};

class DistributedDem {
 public:
  /// `particles` is this rank's part of the powder, split in any way (each particle on exactly one rank). The
  /// walls may move (every rank has them all; a rank's new engine after a redistribution builds their lists
  /// where they are then).
  /// With `restored`, the contact state of the whole powder as a saved bed holds it (keyed by ids, every rank
  /// passing all of it): the histories go with their particles, and the particles' forces are taken as they
  /// are in `particles` (a saved bed's last evaluation) instead of evaluated.
  DistributedDem(const Communicator& comm, const DemParams& params, const ParticleStore& particles,
                 std::vector<PlaneWall> walls, const DecompositionParams& decomposition = {},
                 const ContactState* restored = nullptr);
  /// The state archive_state wrote on this rank, read from `a` (a decomposed preparation's checkpoint, whose
  /// params and walls change between its phases).
  DistributedDem(const Communicator& comm, const DemParams& params, std::vector<PlaneWall> walls,
                 const DecompositionParams& decomposition, ArchiveReader& a);

  DistributedDem(const DistributedDem& other) { *this = other; }
  /// A deep copy (the engine included) that keeps the communicator and the listener.
  DistributedDem& operator=(const DistributedDem& other);

  /// step() = begin_step() + finish_step(). Between the two the owned particles may take forces from outside
  /// (add_force: particle-face contacts); finish_step() sends the owners' totals to their ghosts, then kicks.
  void step();
  /// The drift, the redistribution if any rank's list is stale, the forces, and the ghosts' forces back to
  /// their owners.
  void begin_step();
  void finish_step();
  /// Adds force and torque to owned particle i (an engine index) between begin_step() and finish_step(), or
  /// after construction (the initial accelerations: then call share_forces()).
  void add_force(Index i, const Vec3& force, const Vec3& torque) { engine_->add_force(i, force, torque); }
  /// The owners' totals to their ghosts (after add_force at construction).
  void share_forces() { send_totals(); }
  /// Books this rank's share of energy exchanged with outside boundaries (DemSystem::add_boundary_energy).
  void add_boundary_energy(const ContactDissipation& dissipated, double wall_work) {
    engine_->add_boundary_energy(dissipated, wall_work);
  }
  /// Adds to the powder's initial energy: `total` is the sum over the ranks, the same on every rank.
  void add_initial_energy(double total) { initial_total_ += total; }
  void set_listener(RedistributionListener* listener) { listener_ = listener; }

  // Changes between steps, each called on every rank with the same arguments (the preparation's operations,
  // DemSystem's of the same names): each redistributes the powder at once, so that the ghosts and the
  // exchange lists follow, and the ledger's initial total takes the jump of the stored energy as in one
  // engine.
  /// Adds particles (every rank passes the whole list; each keeps those its box holds); their forces and
  /// the others' at the current state are recomputed, histories not advanced.
  void add_particles(const std::vector<ParticleInit>& particles);
  /// Removes the particles with these ids (every rank passes the whole list), with their contacts.
  void remove_particles(const std::vector<std::uint64_t>& ids);
  /// DemSystem::set_contact_law on every rank (the halo follows the adhesion range).
  void set_contact_law(const ContactLaw& law);
  /// DemSystem::set_stiffness: the stored tangential springs and rolling angles scaled by k_T,old / k_T,new,
  /// the forces recomputed at the current state.
  void set_stiffness(double normal_stiffness, double tangential_stiffness, double dt);
  void set_gravity(const Vec3& gravity);
  /// DemSystem::scale_rotational_inertia on every rank (the owned particles and the ghosts).
  void scale_rotational_inertia(double factor);
  void set_wall_motion(std::size_t w, WallMotion motion);
  const DemParams& params() const { return params_; }
  const std::vector<PlaneWall>& walls() const { return walls_; }

  /// The powder's energy ledger summed over the ranks (the same on every rank).
  EnergyLedger energy() const;
  /// Every particle of the powder, sorted by id, on every rank (tests and small cases: O(N) per rank).
  std::vector<ParticleRecord> gather_all() const;
  /// The particles of `ids` (those that exist), sorted by id, on every rank: O(ids) per rank.
  std::vector<ParticleRecord> gather(const std::vector<std::uint64_t>& ids) const;
  /// This rank's owned particles, in the engine's order.
  ParticleStore owned_particles() const;
  /// Touching contacts (g_N <= 0) of each owned particle, in the order of owned_particles(), walls and the
  /// pairs other ranks evaluate included (collective: the ghosts' counts go back to their owners).
  std::vector<int> owned_contact_counts() const;
  /// The force the particles exert on plane wall w, summed over the ranks [N].
  Vec3 wall_force(std::size_t w) const;

  double time() const { return engine_->time(); }
  const Decomposition& decomposition() const { return decomposition_; }
  std::size_t n_owned() const { return n_owned_; }
  std::size_t n_ghosts() const { return ghost_index_.size(); }
  /// Rebuilds of the decomposition (migration, ghosts, engine) since the start, the first included.
  std::int64_t n_redistributions() const { return n_redistributions_; }
  std::int64_t n_rebalances() const { return n_rebalances_; }
  /// Owned particles sent out as ghosts (a particle counts once per rank it goes to).
  std::size_t n_sent() const {
    std::size_t n = 0;
    for (const auto& to_rank : sent_index_) n += to_rank.size();
    return n;
  }
  /// Wall time of this rank's steps by part, since the start [s]: the drift, the staleness reduction with the
  /// redistributions, the forces,
  /// the force exchange (waiting for the other ranks included) and the second half kick.
  struct Timings {
    double drift = 0.0, redistribute = 0.0, forces = 0.0, exchange = 0.0, kick = 0.0;
  };
  const Timings& timings() const { return timings_; }
  const DemSystem& engine() const { return *engine_; }

  /// Reads or writes this rank's whole state between steps (core/archive.hpp): the decomposition, the engine
  /// with its ghosts, the exchange lists, the ledger carried over. A DistributedDem built on the same ranks
  /// from the same case and given each rank's archive steps on bit for bit (a decomposed run's checkpoints,
  /// one file per rank).
  template <class Archive>
  void archive_state(Archive& a);

 private:
  /// Migrates `owned` with `contacts`, re-balances if the shares drifted, exchanges the ghosts and builds the
  /// engine on the result.
  void redistribute(ParticleStore owned, ContactState contacts, bool restore = false);
  /// The ghosts' forces back to their owners, then the owners' totals out to the ghosts.
  void exchange_forces() {
    return_ghost_forces();
    send_totals();
  }
  void return_ghost_forces();
  void send_totals();
  /// Runs `change` and books the jump of the stored energy into the initial total, as one engine does.
  void booking_the_jump(const std::function<void()>& change);
  /// The halo for the particles of this rank's `owned` (the largest radius over the ranks) and params_.
  void update_halo(const ParticleStore& owned);
  /// A new engine on `owned` with `contacts` (migrated and re-balanced as at a redistribution), the
  /// accumulated ledger carried over; with `recompute` the forces at the current state, exchanged.
  void rebuild(ParticleStore owned, ContactState contacts, bool recompute);

  Communicator comm_;
  DemParams params_;
  std::vector<PlaneWall> walls_;
  DecompositionParams decomposition_params_;
  double halo_ = 0.0;
  Box bounds_;
  Decomposition decomposition_;
  std::unique_ptr<DemSystem> engine_;
  std::size_t n_owned_ = 0;
  std::vector<Index> ghost_index_;              ///< engine index of each ghost, in the layer's order
  std::vector<int> ghost_owner_;                ///< the rank owning each ghost
  std::vector<std::vector<Index>> sent_index_;  ///< per rank, the engine indices of the owned particles sent
  std::vector<std::size_t> sent_count_;         ///< per rank, sent_index_[r].size(): what comes back from r
  std::vector<std::size_t> ghost_count_;        ///< per rank, the ghosts it owns here: what comes from r
  EnergyLedger carried_;                        ///< accumulated terms of the engines replaced (this rank's)
  double initial_total_ = 0.0;                  ///< the powder's initial energy, summed over the ranks
  std::int64_t n_redistributions_ = 0, n_rebalances_ = 0;
  Timings timings_;
  RedistributionListener* listener_ = nullptr;
};

template <class Archive>
void DistributedDem::archive_state(Archive& a) {
  std::int32_t n_ranks = comm_.size();
  a("distributed.ranks", n_ranks);
  if constexpr (Archive::kReading) {
    if (n_ranks != comm_.size())
      a.fail("the state of a run on {} ranks, read on {}: go on with mpirun -np {}", n_ranks, comm_.size(),
             n_ranks);
  }
  a("distributed.halo", halo_), a("distributed.bounds", bounds_);
  decomposition_.archive_state(a);
  if constexpr (Archive::kReading) engine_ = std::make_unique<DemSystem>(params_, ParticleStore{}, walls_);
  engine_->archive_state(a);
  std::vector<std::uint8_t> ghost = engine_->ghost_flags();
  a("distributed.ghost", ghost);
  if constexpr (Archive::kReading) engine_->restore_ghost_flags(std::move(ghost));
  a("distributed.n_owned", n_owned_), a("distributed.ghost_index", ghost_index_);
  a("distributed.ghost_owner", ghost_owner_), a("distributed.sent_index", sent_index_);
  a("distributed.sent_count", sent_count_), a("distributed.ghost_count", ghost_count_);
  a("distributed.carried", carried_), a("distributed.initial_total", initial_total_);
  a("distributed.n_redistributions", n_redistributions_), a("distributed.n_rebalances", n_rebalances_);
  a("distributed.timings", timings_);
}

}  // namespace pdamp::dem
