#pragma once
// The powder: particles, their contacts with each other and with plane walls, integrated by velocity Verlet
// (docs/model.md section 2).
//
// Parallel work: at every neighbour-list build the particles are sorted into slabs (neighbour_search.hpp), so
// that pairs only join a slab to itself or to the next. Forces are then accumulated straight into the
// particle arrays, even slabs first and odd slabs second, each slab by one thread in evaluation order (each
// thread keeping a fixed block of slabs): no races, and every sum runs in the same order whatever the number
// of threads. Results are therefore bit-identical for any thread count (docs/dem.md), and the slabs are also
// the natural unit of a later domain decomposition.
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/vec3.hpp"
#include "dem/contact_law.hpp"
#include "dem/energy_ledger.hpp"
#include "dem/neighbour_search.hpp"
#include "dem/pair_history.hpp"
#include "dem/particles.hpp"
#include "dem/plane_wall.hpp"

namespace pdamp::dem {

/// The state of the particle contacts at the current step (walls excluded).
struct ContactCensus {
  std::size_t n_touching = 0;  ///< pairs with g_N <= 0
  std::size_t n_sliding = 0;   ///< touching pairs at the Coulomb limit, |f_CT| = mu |f_CN| (f_CN > 0)
  double max_overlap = 0.0;    ///< largest -g_N of the pairs [m]
};

struct DemParams {
  ContactLaw law;
  double density = 0.0;  ///< particle material density [kg/m^3]
  Vec3 gravity;          ///< [m/s^2]
  double dt = 0.0;       ///< time step [s]
  double skin = 0.0;     ///< Verlet skin [m]; the list is rebuilt when a particle has moved skin/2
  int n_threads = 1;
};

/// The contact state of an engine between steps, keyed by particle ids (DemSystem::contact_state): every
/// active pair history (touching, or engaged by adhesion) with the pair's lower id first, every active wall
/// history, the clock. With the particles (ParticleStore, in the engine's order) and the walls it is what a
/// saved bed holds (scenario::save_bed).
struct ContactState {
  struct Pair {
    std::uint64_t id_lower = 0, id_upper = 0;
    ContactHistory history;  ///< as seen from the lower id's particle
    RollingHistory rolling;
  };
  struct Wall {
    std::uint32_t wall = 0;
    std::uint64_t id = 0;
    ContactHistory history;
    RollingHistory rolling;
  };
  /// The forces of the last evaluation, which the next half kick uses.
  struct Body {
    std::uint64_t id = 0;
    Vec3 force, torque;
  };
  std::vector<Pair> pairs;
  std::vector<Wall> walls;
  std::vector<Body> bodies;
  double time = 0.0;
  std::int64_t step_count = 0;
};

/// Whether set_stiffness with these values changes `params` (the values must be > 0: an error names them).
bool stiffness_changes(const DemParams& params, double normal_stiffness, double tangential_stiffness,
                       double dt);

class DemSystem {
 public:
  DemSystem(const DemParams& params, ParticleStore particles, std::vector<PlaneWall> walls);
  /// An engine of one rank of a decomposed powder (docs/scaling.md): `ghost[i]` marks particle i as a copy of
  /// a particle another rank owns. A ghost is integrated like any particle (its owner's force is put in with
  /// set_force before finish_step), touches no plane wall and counts in no state energy; of its pairs only
  /// those with an owned particle of lower id are evaluated here (the others on the rank owning the lower
  /// id).
  DemSystem(const DemParams& params, ParticleStore particles, std::vector<PlaneWall> walls,
            std::vector<std::uint8_t> ghost);

  /// One velocity-Verlet step: half kick, drift, forces at x_{n+1} with half-step velocities, half kick.
  void step();

  /// The step in two parts, for boundaries outside the engine (the coupling's structure faces):
  /// begin_step() does the half kick, the drift and every internal force at x_{n+1} (pairs, plane walls);
  /// the caller may then add further contact forces with add_force() (based on the positions and the
  /// half-step velocities, which begin_step leaves in place) and must end with finish_step(), the second
  /// half kick. step() is begin_step() + finish_step(). The pair forces depend on nothing outside the engine,
  /// so a caller that iterates on its boundary keeps them and re-evaluates only its own forces.
  void begin_step();
  void finish_step();
  /// begin_step() in its two parts, for a decomposed powder that must agree on a list rebuild across ranks
  /// between them: drift() is the half kick and the drift; list_is_stale() says whether evaluate_forces(),
  /// the forces at x_{n+1}, will rebuild the neighbour list first.
  void drift();
  bool list_is_stale() const { return stale_ || walls_moved_half_skin(); }
  void evaluate_forces();
  /// Replaces particle i's force and torque (a ghost's, by its owner's, before finish_step).
  void set_force(Index i, const Vec3& force, const Vec3& torque) {
    particles_.force[i] = force;
    particles_.torque[i] = torque;
  }
  /// Which particles are ghosts (empty for an engine without).
  const std::vector<std::uint8_t>& ghost_flags() const { return ghost_; }
  /// Gives an engine just read from an archive its ghost flags, in the archived particle order (a decomposed
  /// run's checkpoints: the engine's own archive, shared with one-process runs, holds none).
  void restore_ghost_flags(std::vector<std::uint8_t> ghost);
  /// Recomputes every force at the current state, histories not advanced and nothing booked, as the engine
  /// does after add_particles (a decomposed powder changing its particle set or its law across the ranks,
  /// DistributedDem).
  void recompute_forces();
  /// Adds force and torque to particle i's totals (after begin_step, or after construction for the initial
  /// accelerations).
  void add_force(Index i, const Vec3& force, const Vec3& torque) {
    particles_.force[i] += force;
    particles_.torque[i] += torque;
  }
  /// Books energy exchanged with outside boundaries into the ledger: dissipation in their contacts and the
  /// work their motion did on the particles, and (at the start) energy they store initially.
  void add_boundary_energy(const ContactDissipation& dissipated, double wall_work) {
    accumulated_.dissipated_normal += dissipated.normal;
    accumulated_.dissipated_friction += dissipated.friction;
    accumulated_.dissipated_rolling += dissipated.rolling;
    accumulated_.dissipated_adhesion += dissipated.adhesion;
    accumulated_.wall_work += wall_work;
  }
  void add_initial_energy(double energy) { accumulated_.initial_total += energy; }

  double time() const { return time_; }
  std::int64_t step_count() const { return step_count_; }
  const DemParams& params() const { return params_; }
  /// The particles, in the engine's current (spatially sorted) order; ParticleStore::id names them.
  const ParticleStore& particles() const { return particles_; }
  const std::vector<PlaneWall>& walls() const { return walls_; }
  void set_n_threads(int n) { params_.n_threads = n; }
  /// Replaces wall w's prescribed motion from the current step on, e.g. a compression plate that starts once
  /// the powder has settled. The wall must not jump: the new motion's displacement at the current time must
  /// equal the old one (checked to 1e-12 m).
  void set_wall_motion(std::size_t w, WallMotion motion);
  /// Adds particles between steps (a deposition layer, say), with the material density of the params. The
  /// neighbour list is rebuilt at once, keeping every existing pair's history, and the forces at the current
  /// positions are recomputed (histories not advanced, nothing booked), so that the next step starts from a
  /// consistent state. The ledger's initial total grows by the energy added: the closure is unchanged.
  void add_particles(const std::vector<ParticleInit>& particles);
  /// Removes the particles with the given ids (unknown ids are an error) between steps, with their pair and
  /// wall histories; the survivors keep theirs. Forces and ledger as for add_particles.
  void remove_particles(const std::vector<std::uint64_t>& ids);
  /// Replaces the contact law from the next step on (a preparation that deposits with one law and compresses
  /// with another). The stiffnesses and the damping factor must stay (the pair dashpots are sized from them
  /// at list builds); friction, adhesion and rolling resistance may change. Histories are kept: a pair's
  /// tangential spring carries over (re-capped at the new friction by its next evaluation), adhesion switched
  /// off leaves engaged pairs without attraction, rolling resistance switched on starts from zero.
  void set_contact_law(const ContactLaw& law);
  /// Replaces the contact stiffnesses k_N and k_T and the time step from the next step on (a preparation
  /// whose deposition uses another stiffness than its compression, docs/prepare.md). Every stored tangential
  /// gap and rolling angle is scaled by k_T,old / k_T,new, so that each spring keeps the force or moment it
  /// carries; the normal forces follow the new k_N at the current overlaps. The dashpots are resized (a list
  /// rebuild, histories kept), the forces at the current state recomputed (histories not advanced, nothing
  /// booked) and the ledger's initial total takes the jump of the stored energy, as for set_contact_law. The
  /// same stiffnesses and dt change nothing.
  void set_stiffness(double normal_stiffness, double tangential_stiffness, double dt);
  /// The contact state now (see ContactState).
  ContactState contact_state() const;
  /// Puts a saved contact state into an engine just built from the saved particles, walls and params: the
  /// clock, the forces, and each saved history into its pair of the current list and its wall slot (the
  /// list holds every active pair: they lie within the margin). No contact is evaluated, so the histories are
  /// the saved ones to the bit; the ledger starts afresh. Stepping on is not bit-identical to the saved run,
  /// whose list was built earlier (its order decides the sums' rounding); once both rebuild their lists at
  /// the same state, as set_stiffness does, it is.
  void restore_contact_state(const ContactState& state);
  /// The engine built anew on `particles` (with `ghost` flags) under `params` and `walls`, with `state`
  /// restored, as the constructor followed by restore_contact_state gives it, but in this engine's storage
  /// (no fresh pages to fault in) and without the constructor's evaluation of the forces, which the state's
  /// replace: a decomposed powder's redistribution. The ledger starts afresh, its initial total 0; the walls'
  /// forces are the last evaluation's until the next.
  void rebuild_on(const DemParams& params, ParticleStore particles, std::vector<PlaneWall> walls,
                  std::vector<std::uint8_t> ghost, const ContactState& state);
  /// The ledger's accumulated terms (dissipation and wall work) since the ledger started.
  const EnergyLedger& accumulated() const { return accumulated_; }
  /// Replaces the gravity from the next step on (a preparation that compresses without weight). The
  /// ledger's initial total takes the jump of the gravitational potential, as for set_contact_law.
  void set_gravity(const Vec3& gravity);
  /// Multiplies every particle's rotational inertia by `factor` (> 0) from the next step on: a quasi-static
  /// device of the packing preparation (docs/prepare.md, "The phases' time steps"), which slows the
  /// rotational modes that a packing at rest holds at the explicit scheme's stability limit. The static
  /// states do not depend on the inertia. The ledger counts the rotational kinetic energy at the inertia the
  /// particles move with, and its initial total takes the jump.
  void scale_rotational_inertia(double factor);
  /// Selects the SIMD batch kernel for pair contacts (default) or the scalar reference kernel (tests). Choose
  /// before the first step: the reference kernel leaves the stored gaps of pairs that stay apart untouched,
  /// which the batch kernel's ledger would read.
  void use_batch_kernel(bool on) { use_batch_kernel_ = on; }

  /// Force the particles exert on wall w at the current step [N].
  Vec3 wall_force(std::size_t w) const { return wall_force_[w]; }
  /// The energy ledger at the current step (state terms are computed here).
  EnergyLedger energy() const;
  /// Number of touching contacts (g_N <= 0) of each particle, walls included.
  std::vector<int> contact_counts() const;
  std::size_t n_touching_contacts() const;
  /// Touching and sliding pairs and their largest overlap, from the pair histories of the last evaluation.
  ContactCensus contact_census() const;
  std::size_t n_neighbour_pairs() const { return pairs_.n_pairs(); }
  std::size_t n_slabs() const { return slab_offsets_.size() - 1; }
  std::int64_t n_list_builds() const { return n_list_builds_; }
  /// Largest overlap -g_N over all contacts, walls included [m].
  double max_overlap() const;
  /// The same from the gaps the last force evaluation stored (no geometry: cheap enough for every step).
  /// Equals max_overlap() after a step (MaxOverlap test).
  double max_overlap_evaluated() const;
  /// Index of the particle with the given id, or size() if there is none.
  Index index_of(std::uint64_t id) const;

  /// Reads or writes every member that changes while the engine runs (core/archive.hpp; docs/reliability.md,
  /// "Restart"): the particles in their current order, the neighbour list with its slabs, evaluation order
  /// and histories, the wall lists and histories, the clock and the ledger. An engine built from the same
  /// particles, walls and params and then given the archive steps on bit for bit as the one that wrote it.
  /// The walls' prescribed motions and the contact law are the case's and are not archived.
  template <class Archive>
  void archive_state(Archive& a);

  /// The half neighbour list, for tests.
  const PairList& pair_list() const { return pairs_; }

 private:
  /// Partial sums of one slab, reduced in slab order.
  struct SlabSums {
    ContactDissipation dissipated;
    double wall_work = 0.0;
    std::vector<Vec3> wall_force;

    void reset() {
      dissipated = ContactDissipation{};
      wall_work = 0.0;
      std::fill(wall_force.begin(), wall_force.end(), Vec3{});
    }
    void add(const ContactDissipation& d) {
      dissipated.normal += d.normal;
      dissipated.friction += d.friction;
      dissipated.rolling += d.rolling;
      dissipated.adhesion += d.adhesion;
    }
  };
  template <bool kAdhesion, bool kRolling, bool kLedger>
  void compute_forces(double history_dt);
  template <bool kAdhesion, bool kRolling, bool kLedger>
  void compute_slab(std::size_t slab, double history_dt);
  /// The slab's pairs through the chunk kernels (no driven particles): the AVX-512 one for the default law,
  /// the general one with adhesion or rolling resistance.
  template <bool kAdhesion, bool kRolling, bool kLedger>
  void compute_slab_pairs_batched(std::size_t slab, double history_dt);
  /// The slab's pairs through the scalar reference kernel.
  template <bool kAdhesion, bool kRolling, bool kLedger>
  void compute_slab_pairs_reference(std::size_t slab, double history_dt);
  template <bool kAdhesion, bool kRolling, bool kLedger>
  void compute_slab_walls(std::size_t slab, double history_dt);
  void rebuild_neighbour_list();
  /// The laws, and the per-wall and wall-slot arrays sized for the particles and walls, contacts cleared
  /// (the constructor and rebuild_on).
  void set_up_arrays();
  /// restore_contact_state without the ledger.
  void restore_histories(const ContactState& state);
  /// The wall neighbour lists at the walls' positions now (part of every list build).
  void build_wall_lists();
  /// The wall laws and the kernels for params_.law (the constructor and set_contact_law).
  void choose_laws();
  /// After the particle set changed: wall histories re-laid out, the list rebuilt, forces recomputed, ledger
  /// adjusted. `previous_index[k]` is the index particle k had before (kNoIndex for a new particle).
  void reindex(const std::vector<Index>& previous_index, std::size_t n_before, double energy_before);
  /// Thread t's block of slabs (of n_threads): contiguous, starting at an even slab, each block as close to
  /// an equal share of the estimated work (slab_work_prefix_) as whole slab pairs allow.
  std::pair<std::size_t, std::size_t> slab_block(int t, int n_threads) const;
  /// The estimated work of the slabs, from the list just built (touching pairs, apart pairs, particles, wall
  /// entries): prefix sums over the slabs. Only the split between threads depends on it, not a result.
  void estimate_slab_work();
  /// The particles of thread t's block of slabs (of n_threads), the unit of the integration sweeps.
  std::pair<Index, Index> particle_block(int t, int n_threads) const;
  /// Whether a wall has moved more than skin/2 along its normal since the last list build.
  bool walls_moved_half_skin() const;
  /// The gap of pair (a, b) at the previous step, estimated as x - dt v (v the half-step velocities during a
  /// step), which the SIMD kernel's ledger takes from the history of a pair new to the list.
  double gap_one_step_back(Index a, Index b) const {
    const auto& x = particles_.position;
    const auto& v = particles_.velocity;
    return norm(x[b] - x[a] - params_.dt * (v[b] - v[a])) - (particles_.radius[a] + particles_.radius[b]);
  }
  /// Drops from the list just built the pairs of two ghosts and those of a ghost whose owned partner has the
  /// higher id: another rank evaluates them.
  void drop_pairs_evaluated_elsewhere();

  DemParams params_;
  ParticleStore particles_;
  std::vector<PlaneWall> walls_;
  std::vector<ContactLaw> wall_laws_;
  void (DemSystem::*compute_)(double) = nullptr;          ///< with the ledger
  void (DemSystem::*compute_initial_)(double) = nullptr;  ///< without (initial accelerations)

  bool has_kinematic_ = false;
  std::vector<std::uint8_t> ghost_;  ///< per particle, permuted with them; empty without ghosts
  bool stale_ = false;               ///< set by drift(), cleared by evaluate_forces()
  bool use_batch_kernel_ = true;
  double time_ = 0.0;
  std::int64_t step_count_ = 0;

  // Neighbour list, slabs, and the per-pair history parallel to the list.
  PairList pairs_;
  std::vector<std::uint32_t> slab_offsets_;
  std::vector<double> slab_work_prefix_;  ///< n_slabs() + 1 prefix sums of the estimated work per slab
  std::vector<Vec3> position_at_build_;
  std::int64_t n_list_builds_ = 0;
  // The per-pair arrays below are in evaluation order (pair_eval_): in each slab the pairs that touched at
  // the list build first, then the others.
  std::vector<std::uint32_t> pair_eval_;      ///< evaluation index of list pair k
  std::vector<std::uint32_t> slab_live_end_;  ///< per slab: where its pairs apart at the build begin
  std::vector<Index> pair_owner_;             ///< i of each pair (the row of the CSR list)
  std::vector<Index> pair_partner_;           ///< j of each pair
  PairHistoryColumns pair_history_;
  /// Set between a change of the particle set and the next list build: the index each particle had when the
  /// current list was built (kNoIndex for a new one); empty when the set has not changed.
  std::vector<Index> index_at_build_;
  PairList spare_pairs_;  ///< the previous list and histories, kept for their storage
  PairHistoryColumns spare_history_;
  std::vector<std::uint32_t> spare_eval_;
  std::vector<double> pair_damping_;  ///< d_N of each pair, from its m_eff
  std::vector<double> wall_damping_;  ///< d_N of each particle against a wall (m_eff = m_i)

  // Wall neighbour lists, built with the pair list: for wall w and slab s, the particles
  // wall_list_[wall_list_offsets_[w * n_slabs + s] ...) whose gap was at most skin (+ adhesion distance) at
  // the build. The list is stale once a particle or a wall has moved skin/2, so no other particle can touch.
  std::vector<std::uint32_t> wall_list_offsets_;
  std::vector<Index> wall_list_;
  std::vector<Vec3> wall_point_at_build_;
  // Particle-wall contacts, [w * n_particles + i] (wall-major, so that a wall screens its particles in one
  // sweep); permuted with the particles.
  std::vector<ContactHistory> wall_history_;
  std::vector<std::uint8_t> wall_active_;
  std::vector<RollingHistory> wall_rolling_;
  std::vector<ContactHistory> spare_wall_history_;  ///< the previous build's, kept for their storage
  std::vector<std::uint8_t> spare_wall_active_;
  std::vector<RollingHistory> spare_wall_rolling_;

  // Per-step wall kinematics.
  std::vector<Vec3> wall_point_, wall_normal_, wall_step_, wall_velocity_;
  std::vector<std::uint8_t> wall_moves_;
  std::vector<Vec3> wall_force_;
  std::vector<SlabSums> slab_sums_;
  EnergyLedger accumulated_;  ///< only the accumulated terms are kept up to date
};

template <class Archive>
void DemSystem::archive_state(Archive& a) {
  particles_.archive_state(a);
  a("dem.has_kinematic", has_kinematic_), a("dem.time", time_), a("dem.step_count", step_count_);
  a("dem.list.offsets", pairs_.offsets), a("dem.list.partners", pairs_.partners);
  a("dem.slab_offsets", slab_offsets_), a("dem.position_at_build", position_at_build_);
  a("dem.n_list_builds", n_list_builds_), a("dem.pair_eval", pair_eval_),
      a("dem.slab_live_end", slab_live_end_);
  a("dem.pair_owner", pair_owner_), a("dem.pair_partner", pair_partner_);
  pair_history_.archive_state(a);
  a("dem.index_at_build", index_at_build_), a("dem.pair_damping", pair_damping_);
  a("dem.wall_damping", wall_damping_), a("dem.wall_list_offsets", wall_list_offsets_);
  a("dem.wall_list", wall_list_), a("dem.wall_point_at_build", wall_point_at_build_);
  a("dem.wall_history", wall_history_), a("dem.wall_active", wall_active_),
      a("dem.wall_rolling", wall_rolling_);
  a("dem.wall_point", wall_point_), a("dem.wall_normal", wall_normal_), a("dem.wall_step", wall_step_);
  a("dem.wall_velocity", wall_velocity_), a("dem.wall_moves", wall_moves_), a("dem.wall_force", wall_force_);
  a("dem.ledger", accumulated_);
  if (slab_sums_.size() != n_slabs()) {
    slab_sums_.resize(n_slabs());
    for (SlabSums& s : slab_sums_) s.wall_force.assign(walls_.size(), Vec3{});
  }
  estimate_slab_work();
}

}  // namespace pdamp::dem
