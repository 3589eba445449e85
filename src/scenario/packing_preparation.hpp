#pragma once
// Powder packing preparation, step 1 of the benchmark (docs/model.md section 5; docs/prepare.md gives the
// procedure and the measurements behind its choices). One protocol for a whole list of target densities:
//
//   1. deposition: the powder of the densest target's bed (Phi_max x the cavity's cross-section x its length
//      plus a headroom) is deposited in a container with the cavity's cross-section, either dropped at once
//      from a Cartesian grid (`grid`) or rained in grid layers from just above the growing bed (`rain`), and
//      left to come to rest, under the preparation's contact law (its own friction, adhesion and rolling
//      resistance: a cohesive powder that does not roll freely forms a loose bed);
//   2. compression: a displacement-controlled plate moves down at a constant speed through every target; the
//      density that counts is that of the cavity-sized box at the bottom, [0, L] (caps beyond its faces cut);
//   3. for each target, once the particles whose centres lie below L (1 + closing_strain) hold the target's
//      volume (Phi x cross-section x L), a copy of the bed is taken: those particles are kept (the lowest by
//      centre, as many as hold the volume), the others removed, and a closing plate compresses the column by
//      the closing strain into the box [0, L], so that the top face, a cut through the bed, becomes a wall
//      layer as the plate's was; the packing relaxes there until at rest and is extracted with every face a
//      wall, as in the cavity. The compression of the original bed goes on to the next target.
//
// The invariant of the protocol: every packing of one run comes from the same bed and the same compression,
// so a study across the targets varies the density and nothing else of the preparation.
//
// Other choices:
// - the container walls and the plate are frictionless by default, so that the plate compresses the bed
//   evenly instead of being carried by the side walls (Janssen);
// - a target below the density the deposited box already has, or above the density at which the bed jams,
//   is an error naming that density and the knob to turn.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/run_control.hpp"
#include "core/vec3.hpp"
#include "dem/contact_law.hpp"
#include "dem/dem_system.hpp"
#include "dem/particle_generation.hpp"
#include "dem/plane_wall.hpp"
#include "scenario/observer.hpp"
#include "scenario/prep_powder.hpp"

namespace pdamp::scenario {

/// Volume of the sphere of centre height `centre` and radius r between the planes z = a and z = b (a <= b):
/// the integral of pi (r^2 - (z - centre)^2) dz over [a, b] intersected with [centre - r, centre + r] [m^3].
double sphere_volume_in_slab(double centre, double radius, double a, double b);

/// Volume of a sphere inside the box [lo, hi]: the sphere minus its caps beyond each of the six planes
/// (spherical caps, pi h^2 (3 r - h) / 3 for a cap of height h). Exact unless two caps intersect, i.e. unless
/// the sphere reaches beyond two faces of an edge at once by more than about (1 - 1/sqrt 2) r: contact
/// overlaps with the walls are far smaller.
double sphere_volume_in_box(const Vec3& centre, double radius, const Vec3& lo, const Vec3& hi);

/// Packing density of spheres in the box [lo, hi]: their volume inside it (sphere_volume_in_box) / its
/// volume.
double packing_density_in_box(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                              const Vec3& lo, const Vec3& hi);

/// The highest particle top (z + r) over the centres in each square column of width `cell` of the
/// cross-section [0, size.x] x [0, size.y], row by row (0 for an empty column).
std::vector<double> column_tops(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                                double size_x, double size_y, double cell);

/// The surface height of a bed on the floor z = 0 in the cross-section [0, size.x] x [0, size.y]: the mean,
/// over square columns of width `cell`, of the highest particle top (z + r) whose centre lies in the column.
double bed_surface_height(const std::vector<Vec3>& centres, const std::vector<double>& radii, double size_x,
                          double size_y, double cell);

/// How the bed is made (docs/prepare.md). `settle`: docs/model.md's procedure, the grid settles under gravity
/// and a plate compresses it to the cavity. `fill`: for targets below the density the bed settles into, a gas
/// of the particles, frictionless and elastic, without gravity, is compressed affinely (box and positions
/// together) into the cavity and put at rest: a uniform random arrangement at the target density.
enum class PackingMethod { settle, fill };

/// How the bed is deposited (docs/prepare.md, "Deposition"): `grid`, the whole grid dropped at once; `rain`,
/// grid layers inserted one after another from just above the bed's surface with a downward speed, so that
/// every particle lands at about the same, low speed.
enum class DepositionMethod { grid, rain };

struct PackingParams {
  PackingMethod method = PackingMethod::settle;
  dem::SizeDistribution distribution;
  /// Contact law of the preparation (the powder's, with the preparation's friction and surface energy),
  /// density, dt, skin, threads. Gravity acts along -z with magnitude `gravity`; params.gravity is ignored.
  dem::DemParams params;
  double gravity = 9.81;                 ///< [m/s^2]
  double powder_friction = 0.4;          ///< the powder's own mu (metadata; params.law has the preparation's)
  double powder_surface_energy = 0.0;    ///< the powder's own gamma [J/m^2] (metadata, likewise)
  double powder_rolling_friction = 0.0;  ///< the powder's own mu_r (metadata, likewise)
  double restitution = 0.4;              ///< e as given (metadata; the law holds the damping factor)
  double poisson = 0.27;                 ///< nu as given (metadata)
  Vec3 cavity_size{0.018, 0.018, 0.110};  ///< cross-section x, y and length z of the cavity [m]
  double packing_density = 0.58;          ///< target Phi (of this packing; the first of `targets` in a case)
  std::vector<double> targets;            ///< every target Phi, ascending; empty: {packing_density}
  double tolerance = 1e-3;                ///< allowed |Phi - target|
  std::uint64_t seed = 1;
  double wall_friction = 0.0;          ///< container walls, floor and plate
  double random_velocity = 0.05;       ///< uniform [-a, a] per axis at the start, breaks the lattice [m/s]
  double kinetic_energy_ratio = 1e-5;  ///< at rest when E_kin < ratio * sum(m_i) g D50 ...
  double force_balance = 0.01;        ///< ... and, at the end, the walls carry the weight to this fraction of
                                      ///< weight plus plate force
  double compression_speed = 0.05;    ///< plate speed [m/s]
  double deceleration_time = 0.02;    ///< the plate slows down to rest over this time [s]
  double min_relaxation_time = 0.0;   ///< at least this long at the fixed plate [s]; 0: 50 contact times
  double max_relaxation_time = 0.25;  ///< a packing that is not at rest after this long fails [s]
  /// With compression_gravity false: the weight put back onto each closed box over this time, along a half
  /// cosine (docs/prepare.md, "The rests"), instead of at once (0, the reference). A step load rings the
  /// column's bulk mode for most of the rest; a ramp over a few of its periods does not.
  double gravity_ramp = 0.0;  ///< [s]
  /// The particles' rotational inertia multiplied by this from the compression on (the compression, the
  /// closings and the rests; the deposition keeps the spheres' own): a quasi-static device (docs/prepare.md,
  /// "The phases' time steps"). At the protocol's 7.5 steps per shortest contact the rotational modes of a
  /// packing at rest lie beyond the explicit scheme's damped stability limit, and its contacts slide for
  /// numerical reasons; four times the inertia halves those modes' frequencies. 1: none.
  double rotational_inertia_scale = 1.0;
  double max_overlap = 0.05;  ///< largest overlap allowed while compressing, / D50
  double max_time = 2.0;      ///< simulated time limit of the whole preparation [s]
  int profile_slices = 10;    ///< slices of the density profile along the cavity's length
  double fill_time = 0.05;    ///< fill: duration of the affine compression [s]
  double gas_velocity = 0.2;  ///< fill: initial velocities uniform in [-a, a] per axis [m/s]
  DepositionMethod deposition = DepositionMethod::grid;
  double rain_speed = 0.2;   ///< rain: downward speed of each inserted layer [m/s]
  double drop_height = 0.0;  ///< rain: insertion height above the landed bed's surface [m]; 0: 2 r_max
  double headroom = 0.0;     ///< bed height above the cavity at the densest target [m]; 0: 5 D50
  /// Each packing is taken as the particles below L (1 + closing_strain) once they hold the target's volume,
  /// and the closing plate compresses them by that strain into the box [0, L].
  double closing_strain = 0.02;
  /// The law of the compression and of closing each packing's box (and of its rest, unless
  /// relax_with_deposition_law): params.law (the deposition's) with these three replaced where they are not
  /// NaN.
  /// The deposition's k_N and dt (docs/prepare.md, "The deposition's stiffness"): NaN and 0 deposit with
  /// params.law's stiffness and params.dt. The compression, the closing and every rest switch to params.law's
  /// k_N and k_T and to params.dt (DemSystem::set_stiffness), so that the packings' overlaps are the
  /// powder's. A deposition at a fixed stiffness gives every powder stiffness the same loose bed.
  double deposition_stiffness = NAN;  ///< [N/m]
  double deposition_dt = 0.0;         ///< [s]
  /// The density the bed's powder is counted for (Phi x cross-section x (L + headroom)); NaN: the densest
  /// target. A larger value deposits the bed of a longer list of targets, so that a target taken alone gets
  /// the packing that list gives it.
  double bed_target = NAN;
  /// A folder for saved beds (docs/prepare.md, "The bed cache"), or empty for none. Used only by a deposition
  /// at its own stiffness, whose bed does not depend on the powder's: the first preparation saves it, the
  /// others with the same deposition read it and go on from the switch to the powder's stiffness, bit for bit
  /// as if they had deposited it.
  std::string bed_cache_dir;
  double compression_friction = NAN;
  double compression_surface_energy = NAN;  ///< [J/m^2]
  double compression_rolling_friction = NAN;

  /// The law of each packing's rest in its closed box, once the closing plate has stopped: the compression's
  /// (false) or the deposition's (true). A weakened compression law that lets the plate reach the dense
  /// targets can let a loose packing slump under its own weight in a tall cavity; the deposition's law holds
  /// it as the plate left it. The closing itself always uses the compression's law.
  bool relax_with_deposition_law = false;
  /// Gravity during the compression and the closing of each box (true), or none (false): with frictionless
  /// side walls and no weight the axial stress is the same all along the column, so the plate compacts it
  /// evenly, and the loose bed cannot slump under its own weight. The closed box rests with gravity.
  bool compression_gravity = true;

  /// params.law with the compression's friction, surface energy and rolling resistance.
  dem::ContactLaw compression_law() const {
    dem::ContactLaw law = params.law;
    if (!std::isnan(compression_friction)) law.friction = compression_friction;
    if (!std::isnan(compression_surface_energy)) law.surface_energy = compression_surface_energy;
    if (!std::isnan(compression_rolling_friction)) law.rolling_friction = compression_rolling_friction;
    if (law.has_adhesion() && law.adhesion_distance == 0.0) law.adhesion_distance = 0.02 * distribution.r_max;
    return law;
  }

  /// The deposition's contact law: params.law with deposition_stiffness, if set, and k_T from it by the
  /// powder's Poisson ratio (as the powder's own k_T is made, so that a deposition at a powder's stiffness is
  /// that powder's to the last bit).
  dem::ContactLaw deposition_law() const {
    dem::ContactLaw law = params.law;
    if (!std::isnan(deposition_stiffness)) {
      law.normal_stiffness = deposition_stiffness;
      law.tangential_stiffness = dem::tangential_stiffness_from_poisson(deposition_stiffness, poisson);
    }
    return law;
  }
  /// Whether the deposition's stiffness or dt differ from the compression's.
  bool deposition_differs() const {
    const dem::ContactLaw law = deposition_law();
    return law.normal_stiffness != params.law.normal_stiffness ||
           (deposition_dt > 0.0 && deposition_dt != params.dt);
  }

  /// `targets`, or {packing_density} when it is empty.
  std::vector<double> target_list() const {
    return targets.empty() ? std::vector<double>{packing_density} : targets;
  }
};

/// A prepared packing: the particles in the cavity-sized box [0, box_size], at rest, and what describes it.
/// read_packing_file() fills the same struct from a file (then only the metadata fields the file holds).
struct PreparedPacking {
  std::vector<dem::ParticleInit> particles;  ///< positions relative to the box's lower corner, at rest
  PackingParams params;                      ///< the inputs it was prepared with
  Vec3 box_size;                             ///< = params.cavity_size
  double packing_density = 0.0;              ///< particle volume inside the box / box volume
  double max_overlap = 0.0;                  ///< largest overlap, particle pairs and walls [m]
  double max_overlap_pair = 0.0;             ///< largest overlap of particle pairs only [m]
  double settled_packing_density = 0.0;      ///< the settled bed's particle volume / (A x surface height)
  double settled_height = 0.0;               ///< bed_surface_height() after settling [m]
  std::vector<double> density_profile;       ///< Phi of equal slices from the floor to the top
  double top_pressure = 0.0;                 ///< force on the plate / cross-section at the end [Pa]
  double bottom_pressure = 0.0;              ///< force on the floor / cross-section at the end [Pa]
  double mean_coordination = 0.0;            ///< 2 x (particle contacts) / particles, walls excluded
  double settle_time = 0.0;                  ///< simulated time of each phase [s]
  double compression_time = 0.0;
  double relaxation_time = 0.0;
  double container_height = 0.0;  ///< height of the initial grid [m]
  double fill_expansion = 0.0;    ///< fill: the initial box / the cavity, per axis (0 for settle)
  std::int64_t n_steps = 0;
  double wall_seconds = 0.0;
  double sliding_fraction = 0.0;  ///< touching particle pairs at the Coulomb limit / touching pairs
  double kinetic_energy =
      0.0;  ///< translational kinetic energy when extracted (before being put at rest) [J]
  /// The particle count; `particles` holds them, except for the packings a resumed preparation made before
  /// its checkpoint (their particles are in their files).
  std::size_t n_particles = 0;
};

/// One row of the compression record: the bed as the plate passes through, or (`packing` >= 0) a packing
/// taken from it, described after its relaxation.
struct CompressionRow {
  double time = 0.0;             ///< s
  double plate_height = 0.0;     ///< m above the floor
  double packing_density = 0.0;  ///< Phi of the box [0, L] (caps beyond its faces cut)
  double plate_pressure = 0.0;   ///< plate force / cross-section [Pa]
  double coordination = 0.0;     ///< 2 x touching particle pairs / particles
  double sliding_fraction = 0.0;
  double max_overlap = 0.0;     ///< largest overlap of particle pairs [m]
  double kinetic_energy = 0.0;  ///< translational [J]
  int packing = -1;             ///< index of the target whose packing this row describes, or -1
};

/// What a preparation produced: one packing per target, ascending, and the compression record.
struct PreparationResult {
  std::vector<PreparedPacking> packings;
  std::vector<CompressionRow> compression;
  double deposited_density = 0.0;      ///< the deposited bed's particle volume / (A x surface height)
  double deposited_box_density = 0.0;  ///< Phi of the box [0, L] after the deposition
  double deposited_height = 0.0;       ///< m
  double deposited_coordination = 0.0;
  double deposition_time = 0.0;           ///< s simulated
  bool bed_from_cache = false;            ///< the bed was read from PackingParams::bed_cache_dir
  std::vector<double> deposited_profile;  ///< Phi of profile_slices slices of the deposited bed
  std::int64_t n_steps = 0;               ///< of the main bed (the branches not counted)
  double wall_seconds = 0.0;
};

enum class PackingPhase { settled, compressed, relaxed, filled };

/// Progress every few hundred steps (DemObserver::on_progress), the end of each phase and each packing as
/// soon as it is ready (so that a long run keeps what it made if a later target fails).
class PackingObserver : public DemObserver {
 public:
  /// On every rank of a decomposed preparation (the powder's queries are collective).
  virtual void on_phase_end(PackingPhase phase, const PrepPowder& powder) {}
  virtual void on_packing(const PreparedPacking& packing, const PrepPowder& relaxed) {}
  /// A preparation goes on from a checkpoint: `so_far` holds what it had made then (the packings without
  /// their particles, which their files hold).
  virtual void on_resumed(const PreparationResult& so_far) {}
};

/// Prepares the packings of every target by params.method (docs/prepare.md). Throws pdamp::Error when a
/// target cannot be reached: below the deposited density, overlaps beyond the limit while compressing, or out
/// of time; the packings made before are in the observer's hands.
///
/// Checkpoints and stops (docs/reliability.md, "Restart and interruption"), settle method only: `control`
/// writes a checkpoint every checkpoint_every steps or checkpoint_wall_seconds of wall time, and on a stop
/// request (then Interrupted); with `control.resume` the preparation goes on from one, bit for bit as if it
/// had not stopped. The steps counted are those of the whole preparation (the bed's and every packing's). A
/// checkpoint is taken only after a step at which no phase checks anything (one in kSafeStepEvery), so the
/// stop comes up to that many steps after the request. The gas fill has no checkpoints: a stop ends it at
/// once, without one.
PreparationResult prepare_packings(const PackingParams& params, PackingObserver& observer,
                                   const RunControl& control = {});
/// The same on the powders `maker` makes: RankPowderMaker decomposes the powder over the ranks (every rank
/// calls this with the same arguments; each writes its own checkpoint through `control`).
PreparationResult prepare_packings(const PackingParams& params, PackingObserver& observer,
                                   const RunControl& control, const PrepPowderMaker& maker);

/// The steps between the points at which a preparation can write a checkpoint.
inline constexpr std::int64_t kSafeStepEvery = 100;

/// The packing of params.packing_density alone (a list of one target).
PreparedPacking prepare_packing(const PackingParams& params, PackingObserver& observer);

/// The gas fill's starting box: the smallest factor s >= 1 such that a grid of pitch `pitch` in the cavity
/// scaled by s about its centre has at least `count` cells.
double fill_expansion(const Vec3& cavity_size, double pitch, std::size_t count);

/// Radii whose volumes add up to Phi x cavity volume, drawn from the distribution in order; the last radius
/// is adjusted within [r_min, r_max] to meet the volume (exact unless the distribution is monodisperse).
std::vector<double> radii_for_volume(const dem::SizeDistribution& distribution, std::uint64_t seed,
                                     double volume);

/// The plate's motion, a displacement table from t0 for a plate at height z_start with its normal along -z:
/// within one step dt down to z_approach (just above the bed, nothing touches it yet), then down at `speed`,
/// slowing down linearly to rest at z_end over the last `deceleration_time` (shortened if the travel is too
/// short). A plate that stops at once rings the compressed bed between floor and plate, a mode that is only
/// weakly damped: each wall contact's dashpot is sized for one particle's mass, the mode moves the whole bed.
/// Displacements are relative to z_reference (default z_start): a plate already displaced from its start
/// position continues without a jump.
dem::WallMotion compression_motion(double t0, double dt, double z_start, double z_approach, double z_end,
                                   double speed, double deceleration_time, double z_reference = NAN);

/// The default time step: the shortest contact (a head-on impact of two particles of the smallest radius,
/// shortest_contact_time()) in 15 steps, as the paper's dt = 2.5 us does for D50 = 1 mm.
double default_time_step(const dem::ContactLaw& law, double density, double r_min);

}  // namespace pdamp::scenario
