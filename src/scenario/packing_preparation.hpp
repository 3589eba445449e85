#pragma once
// Powder packing preparation, step 1 of the benchmark (MODEL.md section 5): particles on a Cartesian grid in
// a container with the cavity's cross-section settle under gravity, then a displacement-controlled plate
// compresses the bed until the box between the floor and the plate, the cavity itself, holds the target
// packing density. docs/prepare.md gives the procedure and the reasons for its choices:
// - the particle count is chosen from the target: the grid holds particles of total volume Phi x cavity
//   volume (the last radius adjusted within [r_min, r_max]), and the plate stops at the cavity's length, so
//   the extraction box is the whole compressed bed and every face of it is a wall, as in the cavity;
// - the container walls and the plate are frictionless by default, so that the plate compresses the bed
//   evenly instead of being carried by the side walls (Janssen);
// - the preparation may use its own friction and surface energy: a target below the density the bed settles
//   into, or above the density at which it jams, is an error naming that density and the knob to turn
//   (adhesion or more friction settles a looser bed, less friction lets it compress further).
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "dem/dem_system.hpp"
#include "dem/particle_generation.hpp"
#include "dem/plane_wall.hpp"
#include "scenario/observer.hpp"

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

/// The surface height of a bed on the floor z = 0 in the cross-section [0, size.x] x [0, size.y]: the mean,
/// over square columns of width `cell`, of the highest particle top (z + r) whose centre lies in the column.
double bed_surface_height(const std::vector<Vec3>& centres, const std::vector<double>& radii, double size_x,
                          double size_y, double cell);

/// How the bed is made (docs/prepare.md). `settle`: MODEL.md's procedure, the grid settles under gravity and
/// a plate compresses it to the cavity. `fill`: for targets below the density the bed settles into, a gas of
/// the particles, frictionless and elastic, without gravity, is compressed affinely (box and positions
/// together) into the cavity and put at rest: a uniform random arrangement at the target density.
enum class PackingMethod { settle, fill };

struct PackingParams {
  PackingMethod method = PackingMethod::settle;
  dem::SizeDistribution distribution;
  /// Contact law of the preparation (the powder's, with the preparation's friction and surface energy),
  /// density, dt, skin, threads. Gravity acts along -z with magnitude `gravity`; params.gravity is ignored.
  dem::DemParams params;
  double gravity = 9.81;               ///< [m/s^2]
  double powder_friction = 0.4;        ///< the powder's own mu (metadata; params.law has the preparation's)
  double powder_surface_energy = 0.0;  ///< the powder's own gamma [J/m^2] (metadata, likewise)
  double restitution = 0.4;            ///< e as given (metadata; the law holds the damping factor)
  double poisson = 0.27;               ///< nu as given (metadata)
  Vec3 cavity_size{0.018, 0.018, 0.110};  ///< cross-section x, y and length z of the cavity [m]
  double packing_density = 0.58;          ///< target Phi
  double tolerance = 1e-3;                ///< allowed |Phi - target|
  std::uint64_t seed = 1;
  double wall_friction = 0.0;          ///< container walls, floor and plate
  double random_velocity = 0.05;       ///< uniform [-a, a] per axis at the start, breaks the lattice [m/s]
  double kinetic_energy_ratio = 1e-5;  ///< at rest when E_kin < ratio * sum(m_i) g D50 ...
  double force_balance = 0.01;       ///< ... and, at the end, the walls carry the weight to this fraction of
                                     ///< weight plus plate force
  double compression_speed = 0.05;   ///< plate speed [m/s]
  double deceleration_time = 0.02;   ///< the plate slows down to rest over this time [s]
  double min_relaxation_time = 0.0;  ///< at least this long at the fixed plate [s]; 0: 50 contact times
  double max_overlap = 0.05;         ///< largest overlap allowed while compressing, / D50
  double max_time = 2.0;             ///< simulated time limit of the whole preparation [s]
  int profile_slices = 10;           ///< slices of the density profile along the cavity's length
  double fill_time = 0.05;           ///< fill: duration of the affine compression [s]
  double gas_velocity = 0.2;         ///< fill: initial velocities uniform in [-a, a] per axis [m/s]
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
};

enum class PackingPhase { settled, compressed, relaxed, filled };

/// Progress every few hundred steps (DemObserver::on_progress) and the end of each phase.
class PackingObserver : public DemObserver {
 public:
  virtual void on_phase_end(PackingPhase phase, const dem::DemSystem& system) {}
};

/// Prepares the packing by params.method (docs/prepare.md). Throws pdamp::Error when the target cannot be
/// reached: below the settled density, overlaps beyond the limit while compressing, or out of time.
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
dem::WallMotion compression_motion(double t0, double dt, double z_start, double z_approach, double z_end,
                                   double speed, double deceleration_time);

/// The default time step: the shortest contact (a head-on impact of two particles of the smallest radius,
/// shortest_contact_time()) in 15 steps, as the paper's dt = 2.5 us does for D50 = 1 mm.
double default_time_step(const dem::ContactLaw& law, double density, double r_min);

}  // namespace pdamp::scenario
