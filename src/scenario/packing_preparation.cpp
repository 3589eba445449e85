#include "scenario/packing_preparation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "core/error.hpp"
#include "scenario/dem_case.hpp"
#include "scenario/jammed_box.hpp"

namespace pdamp::scenario {
namespace {

constexpr double kPi = std::numbers::pi;

double sphere_volume(double r) {
  return 4.0 / 3.0 * kPi * r * r * r;
}

/// The preparation's random numbers, from one engine seeded by the case's seed: uniform in [-a, a].
class Jitter {
 public:
  explicit Jitter(std::uint64_t seed) : engine_(seed ^ 0x9e3779b97f4a7c15ull) {}
  double operator()(double a) { return a * (2.0 * static_cast<double>(engine_() >> 11) * 0x1.0p-53 - 1.0); }
  Vec3 vector(double a) { return {(*this)(a), (*this)(a), (*this)(a)}; }  // x, y, z drawn in this order
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

/// A sphere of radius r in grid cell `index` (pitch 2 r_max, cells from `corner`), shifted at random inside
/// the cell so that it stays in it: spheres in different cells never overlap.
Vec3 in_cell(const Vec3& corner, const std::size_t index[3], double pitch, double r_max, double r,
             Jitter& jitter) {
  Vec3 x;
  for (int k = 0; k < 3; ++k)
    x[k] = corner[k] + (static_cast<double>(index[k]) + 0.5) * pitch + jitter(r_max - r);
  return x;
}

/// Translational kinetic energy of the particles [J]. The spin is left out on purpose: a rattler spinning
/// about the normal of its only contact, or against frictionless walls, keeps its spin for ever (point
/// contacts do not resist spin about the normal) without changing the packing.
double kinetic_energy(const dem::ParticleStore& p) {
  double e = 0.0;
  for (dem::Index i = 0; i < p.size(); ++i) e += 0.5 * p.mass[i] * norm2(p.velocity[i]);
  return e;
}

/// Largest particle-particle overlap and the number of touching pairs, from the engine's neighbour list.
struct PairContacts {
  double max_overlap = 0.0;
  std::size_t n_touching = 0;
};
PairContacts pair_contacts(const dem::DemSystem& system) {
  const dem::ParticleStore& p = system.particles();
  const dem::PairList& pairs = system.pair_list();
  PairContacts out;
  for (dem::Index i = 0; i < pairs.n_rows(); ++i) {
    for (std::uint32_t k = pairs.offsets[i]; k < pairs.offsets[i + 1]; ++k) {
      const dem::Index j = pairs.partners[k];
      const double overlap = p.radius[i] + p.radius[j] - norm(p.position[j] - p.position[i]);
      out.max_overlap = std::max(out.max_overlap, overlap);
      out.n_touching += overlap >= 0.0;
    }
  }
  return out;
}

/// Drives the system step by step through the phases, with progress reports and the overall time limit.
class PhaseRunner {
 public:
  PhaseRunner(dem::DemSystem& system, DemObserver& observer, double max_time)
      : system_(system), observer_(observer), max_time_(max_time), start_(clock::now()) {}

  /// One step; `remaining_estimate` is the number of steps still expected, for the progress line's ETA.
  /// `extra_forces`, if given, adds forces between the engine's begin_step() and finish_step().
  void step(std::int64_t remaining_estimate, const std::function<void()>& extra_forces = {}) {
    if (system_.time() + 0.5 * system_.params().dt > max_time_) {
      fail("the preparation did not finish within time.max_duration = {} s of simulated time", max_time_);
    }
    system_.begin_step();
    if (extra_forces) extra_forces();
    system_.finish_step();
    const std::int64_t s = system_.step_count();
    if (s % 200 == 0) {
      observer_.on_progress(
          {s, s + std::max<std::int64_t>(remaining_estimate, 1), system_.time(), seconds()});
    }
  }
  double seconds() const { return std::chrono::duration<double>(clock::now() - start_).count(); }

 private:
  using clock = std::chrono::steady_clock;
  dem::DemSystem& system_;
  DemObserver& observer_;
  double max_time_;
  clock::time_point start_;
};

constexpr std::size_t kFloor = 4, kPlate = 5;  // wall indices of the container: four sides, floor, plate

/// The extraction (both methods): the particles of the box [0, cavity_size] between floor, plate and side
/// walls, at rest, and what describes them; then the check of the target's tolerance.
void extract_packing(const dem::DemSystem& system, const PackingParams& p, const PhaseRunner& run,
                     PreparedPacking& out) {
  const Vec3 size = p.cavity_size;
  const double area = size.x * size.y;
  const dem::SizeDistribution& dist = p.distribution;
  const double r_max = dist.largest_radius();
  const double box_volume = area * size.z;
  const dem::ParticleStore& s = system.particles();
  out.packing_density = packing_density_in_box(s.position, s.radius, Vec3{}, size);
  out.max_overlap = system.max_overlap();
  const PairContacts pairs = pair_contacts(system);
  out.max_overlap_pair = pairs.max_overlap;
  out.mean_coordination = 2.0 * static_cast<double>(pairs.n_touching) / static_cast<double>(s.size());
  out.top_pressure = std::abs(system.wall_force(kPlate).z) / area;
  out.bottom_pressure = std::abs(system.wall_force(kFloor).z) / area;
  const int n_slices = std::max(1, p.profile_slices);
  const double slice = size.z / n_slices;
  out.density_profile.assign(n_slices, 0.0);
  for (dem::Index i = 0; i < s.size(); ++i) {
    for (int k = 0; k < n_slices; ++k) {
      out.density_profile[k] +=
          sphere_volume_in_slab(s.position[i].z, s.radius[i], k * slice, (k + 1) * slice);
    }
  }
  for (double& phi : out.density_profile) phi /= area * slice;
  for (dem::Index i = 0; i < s.size(); ++i) {
    const Vec3& x = s.position[i];
    PDAMP_REQUIRE(x.x > 0.0 && x.x < size.x && x.y > 0.0 && x.y < size.y && x.z > 0.0 && x.z < size.z,
                  "packing: particle {} at [{}, {}, {}] left the container", s.id[i], x.x, x.y, x.z);
    out.particles.push_back(dem::ParticleInit{s.id[i], x, {}, {}, s.radius[i], false});
  }
  std::sort(out.particles.begin(), out.particles.end(),
            [](const dem::ParticleInit& a, const dem::ParticleInit& b) { return a.id < b.id; });
  out.n_steps = system.step_count();
  out.wall_seconds = run.seconds();
  if (std::abs(out.packing_density - p.packing_density) > p.tolerance) {
    fail(
        "packing_density {}: reached {:.5f}, outside the tolerance {} (a monodisperse powder fills the "
        "cavity "
        "only in steps of one particle's volume, {:.3g} of it)",
        p.packing_density, out.packing_density, p.tolerance, sphere_volume(r_max) / box_volume);
  }
}

}  // namespace

double sphere_volume_in_slab(double centre, double radius, double a, double b) {
  const double u1 = std::max(a, centre - radius) - centre;
  const double u2 = std::min(b, centre + radius) - centre;
  if (u2 <= u1) return 0.0;
  const double r2 = radius * radius;
  return kPi * ((r2 * u2 - u2 * u2 * u2 / 3.0) - (r2 * u1 - u1 * u1 * u1 / 3.0));
}

double sphere_volume_in_box(const Vec3& centre, double radius, const Vec3& lo, const Vec3& hi) {
  const double whole = sphere_volume(radius);
  double outside = 0.0;
  for (int k = 0; k < 3; ++k) outside += whole - sphere_volume_in_slab(centre[k], radius, lo[k], hi[k]);
  return std::max(0.0, whole - outside);
}

double packing_density_in_box(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                              const Vec3& lo, const Vec3& hi) {
  double volume = 0.0;
  for (std::size_t i = 0; i < centres.size(); ++i)
    volume += sphere_volume_in_box(centres[i], radii[i], lo, hi);
  return volume / ((hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z));
}

double bed_surface_height(const std::vector<Vec3>& centres, const std::vector<double>& radii, double size_x,
                          double size_y, double cell) {
  const int nx = std::max(1, static_cast<int>(std::floor(size_x / cell)));
  const int ny = std::max(1, static_cast<int>(std::floor(size_y / cell)));
  std::vector<double> top(static_cast<std::size_t>(nx) * ny, 0.0);
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const int ix = std::clamp(static_cast<int>(std::floor(centres[i].x / size_x * nx)), 0, nx - 1);
    const int iy = std::clamp(static_cast<int>(std::floor(centres[i].y / size_y * ny)), 0, ny - 1);
    double& column = top[static_cast<std::size_t>(iy) * nx + ix];
    column = std::max(column, centres[i].z + radii[i]);
  }
  double sum = 0.0;
  for (double h : top) sum += h;
  return sum / static_cast<double>(top.size());
}

std::vector<double> radii_for_volume(const dem::SizeDistribution& distribution, std::uint64_t seed,
                                     double volume) {
  dem::RadiusSampler sample(distribution, seed);
  const double r_min = distribution.smallest_radius();
  const double r_max = distribution.largest_radius();
  std::vector<double> radii;
  double total = 0.0;
  while (true) {
    const double r = sample();
    const double missing = volume - total;
    if (sphere_volume(r) < missing) {
      radii.push_back(r);
      total += sphere_volume(r);
      continue;
    }
    // The last particle: its radius is whatever completes the volume, if that lies in [r_min, r_max]; if the
    // remainder is too small for a particle of its own, the previous particle grows by it instead.
    const double r_last = std::cbrt(missing / (4.0 / 3.0 * kPi));
    if (r_last >= r_min) {
      radii.push_back(r_last);
    } else if (!radii.empty() &&
               std::cbrt(radii.back() * radii.back() * radii.back() + r_last * r_last * r_last) <= r_max) {
      radii.back() = std::cbrt(radii.back() * radii.back() * radii.back() + r_last * r_last * r_last);
    } else if (missing > 0.5 * sphere_volume(r)) {
      radii.push_back(r);  // monodisperse: the nearest whole count
    }
    return radii;
  }
}

dem::WallMotion compression_motion(double t0, double dt, double z_start, double z_approach, double z_end,
                                   double speed, double deceleration_time) {
  const double travel = z_approach - z_end;
  const double t_dec = std::min(deceleration_time, 2.0 * travel / speed);
  const double cruise_time = (travel - 0.5 * speed * t_dec) / speed;
  auto at = [z_start](double z) { return Vec3{0.0, 0.0, z - z_start}; };
  dem::WallMotion m;
  m.kind = dem::WallMotion::Kind::displacement_table;
  m.times = {t0, t0 + dt};
  m.displacements = {Vec3{}, at(z_approach)};
  if (cruise_time > 0.0) {
    m.times.push_back(t0 + dt + cruise_time);
    m.displacements.push_back(at(z_approach - speed * cruise_time));
  }
  constexpr int kRampSegments = 20;
  for (int k = 1; t_dec > 0.0 && k <= kRampSegments; ++k) {
    const double tau = t_dec * k / kRampSegments;
    m.times.push_back(t0 + dt + cruise_time + tau);
    m.displacements.push_back(at(z_approach - speed * cruise_time - speed * (tau - 0.5 * tau * tau / t_dec)));
  }
  m.displacements.back() = at(z_end);  // exactly, whatever the round-off
  return m;
}

double default_time_step(const dem::ContactLaw& law, double density, double r_min) {
  return shortest_contact_time(law, density, r_min) / 15.0;
}

double fill_expansion(const Vec3& cavity_size, double pitch, std::size_t count) {
  auto cells = [&](double s) {
    double n = 1.0;
    for (int k = 0; k < 3; ++k) n *= std::floor(s * cavity_size[k] / pitch);
    return n;
  };
  double s = 1.0;
  while (cells(s) < static_cast<double>(count)) s *= 1.001;
  return s;
}

namespace {

/// The gas fill (PackingMethod::fill, docs/prepare.md): the particles, at random cells of a grid in the
/// cavity scaled up by fill_expansion(), are frictionless, elastic and without gravity, while the box shrinks
/// linearly to the cavity over fill_time. The gas moves with a uniform converging flow,
/// u(x, t) = (x - c) L'(t) / L(t) about the centre c (L the box's size), plus random velocities: the walls
/// move with the particles next to them and the density stays uniform whatever the speed (walls alone moving
/// in would sweep the particles into dense layers at the faces). Compression heats a dense gas strongly (the
/// work p dV of a pressure that grows steeply with the density), so a thermostat holds the velocities
/// relative to the flow at their initial mean square: a drag -m (v - u) / tau, with 1 / tau = (T / T_0 - 1) /
/// t_T while the gas is hotter than at the start (Berendsen's weak coupling, t_T = 20 shortest contact
/// times). The random motion mixes the gas and makes the arrangement random. At the end the particles are put
/// at rest.
PreparedPacking fill_packing(const PackingParams& p, PackingObserver& observer) {
  const dem::SizeDistribution& dist = p.distribution;
  const double r_max = dist.largest_radius();
  const double r_min = dist.smallest_radius();
  const Vec3 size = p.cavity_size;
  const double pitch = 2.0 * r_max;
  const std::vector<double> radii =
      radii_for_volume(dist, p.seed, p.packing_density * size.x * size.y * size.z);
  PDAMP_REQUIRE(p.gas_velocity > 0.0 && p.fill_time > 0.0,
                "packing: the gas fill needs gas_velocity {} and fill_time {} > 0", p.gas_velocity,
                p.fill_time);
  const double expansion = fill_expansion(size, pitch, radii.size());
  const Vec3 centre = 0.5 * size;
  const Vec3 lo0 = centre - 0.5 * expansion * size, hi0 = centre + 0.5 * expansion * size;
  std::size_t n[3];
  for (int k = 0; k < 3; ++k) n[k] = static_cast<std::size_t>(std::floor(expansion * size[k] / pitch));
  Vec3 offset;
  for (int k = 0; k < 3; ++k)
    offset[k] = lo0[k] + 0.5 * (expansion * size[k] - static_cast<double>(n[k]) * pitch);

  // Cells chosen at random, so that a partly filled grid has no empty layer at one end.
  Jitter jitter(p.seed);
  std::vector<std::size_t> cells(n[0] * n[1] * n[2]);
  for (std::size_t c = 0; c < cells.size(); ++c) cells[c] = c;
  std::shuffle(cells.begin(), cells.end(), jitter.engine());
  // The flow's rate L'(t) / L(t): the box's size is L(t) = L_cavity (s - (s - 1) t / fill_time).
  auto flow_rate = [&](double t) {
    return -(expansion - 1.0) / (expansion * p.fill_time - (expansion - 1.0) * std::min(t, p.fill_time));
  };
  dem::ParticleStore store;
  store.reserve(radii.size());
  for (std::size_t c = 0; c < radii.size(); ++c) {
    const std::size_t cell = cells[c];
    const std::size_t index[3] = {cell % n[0], (cell / n[0]) % n[1], cell / (n[0] * n[1])};
    dem::ParticleInit q;
    q.id = c;
    q.radius = radii[c];
    q.position = in_cell(offset, index, pitch, r_max, radii[c], jitter);
    q.velocity = flow_rate(0.0) * (q.position - centre) + jitter.vector(p.gas_velocity);
    store.add(q, p.params.density);
  }

  // The gas: the contact stiffness of the powder, no damping, friction or adhesion, no gravity. The box's
  // walls move linearly to the cavity's faces.
  dem::DemParams params = p.params;
  params.gravity = {};
  params.law.damping_factor = 0.0;
  params.law.friction = 0.0;
  params.law.surface_energy = 0.0;
  params.law.rolling_friction = 0.0;
  std::vector<dem::PlaneWall> walls = box_walls(lo0, hi0);
  for (dem::PlaneWall& w : walls) {
    const Vec3 target = dot(w.normal, Vec3{1, 1, 1}) > 0 ? Vec3{} : size;
    w.motion.kind = dem::WallMotion::Kind::displacement_table;
    w.motion.times = {0.0, p.fill_time};
    w.motion.displacements = {Vec3{}, dot(target - w.point, w.normal) * w.normal};
  }
  dem::DemSystem system(params, std::move(store), std::move(walls));
  const double dt = params.dt;
  const auto n_steps = static_cast<std::int64_t>(std::ceil(p.fill_time / dt));
  const double overlap_limit = p.max_overlap * dist.d50;
  // The thermostat, on the half-step velocities at the new positions.
  const double t_contact = shortest_contact_time(params.law, params.density, r_min);
  const double coupling_time = 20.0 * t_contact;
  const double target = p.gas_velocity * p.gas_velocity;  // mean square of the initial random velocities
  auto thermostat = [&] {
    const dem::ParticleStore& q = system.particles();
    const double rate = flow_rate(system.time() - 0.5 * dt);
    double sum = 0.0;
    for (dem::Index i = 0; i < q.size(); ++i) sum += norm2(q.velocity[i] - rate * (q.position[i] - centre));
    const double ratio = sum / static_cast<double>(q.size()) / target;
    if (!(ratio > 1.0)) return;
    const double drag = (ratio - 1.0) / coupling_time;
    for (dem::Index i = 0; i < q.size(); ++i) {
      system.add_force(i, (-q.mass[i] * drag) * (q.velocity[i] - rate * (q.position[i] - centre)), Vec3{});
    }
  };
  PhaseRunner run(system, observer, p.max_time);
  for (std::int64_t s = 1; s <= n_steps; ++s) {
    run.step(n_steps - s, thermostat);
    if (s % 50 != 0 && s != n_steps) continue;
    const double overlap = system.max_overlap();
    if (overlap > overlap_limit) {
      fail(
          "packing_density {} is out of reach of the gas fill: at t = {:.4g} s of {} s the largest overlap "
          "is "
          "{:.3g} m = {:.3g} D50, above preparation.max_overlap = {} D50 (the gas jams; a longer "
          "preparation.fill_time compresses it more gently)",
          p.packing_density, system.time(), p.fill_time, overlap, overlap / dist.d50, p.max_overlap);
    }
  }
  observer.on_phase_end(PackingPhase::filled, system);
  PreparedPacking out;
  out.params = p;
  out.box_size = size;
  out.container_height = expansion * size.z;
  out.fill_expansion = expansion;
  out.compression_time = system.time();
  extract_packing(system, p, run, out);
  return out;
}

}  // namespace

PreparedPacking prepare_packing(const PackingParams& p, PackingObserver& observer) {
  const dem::SizeDistribution& dist = p.distribution;
  const double r_min = dist.smallest_radius();
  const double r_max = dist.largest_radius();
  const Vec3 size = p.cavity_size;
  const double pitch = 2.0 * r_max;
  PDAMP_REQUIRE(size.x >= pitch && size.y >= pitch && size.z >= pitch,
                "packing: the cavity {} x {} x {} m is narrower than the largest particle ({} m)", size.x,
                size.y, size.z, pitch);
  PDAMP_REQUIRE(p.packing_density > 0.0 && p.packing_density < 1.0, "packing: density {} outside (0, 1)",
                p.packing_density);
  if (p.method == PackingMethod::fill) return fill_packing(p, observer);
  PDAMP_REQUIRE(p.gravity > 0.0, "packing: gravity {} must be > 0 to settle the bed", p.gravity);
  const double area = size.x * size.y;
  const double box_volume = area * size.z;
  const double particle_volume = p.packing_density * box_volume;

  // A Cartesian grid of pitch 2 r_max centred in the cross-section and filled layer by layer from the floor.
  // Each sphere is shifted at random inside its grid cell (it stays inside, so nothing overlaps) and given a
  // small random velocity: both break the lattice, which would otherwise fall as a crystal.
  const std::vector<double> radii = radii_for_volume(dist, p.seed, particle_volume);
  const auto nx = static_cast<std::size_t>(std::floor(size.x / pitch));
  const auto ny = static_cast<std::size_t>(std::floor(size.y / pitch));
  const std::size_t n_layers = (radii.size() + nx * ny - 1) / (nx * ny);
  const Vec3 corner{0.5 * (size.x - static_cast<double>(nx) * pitch),
                    0.5 * (size.y - static_cast<double>(ny) * pitch), 0.0};
  Jitter jitter(p.seed);
  dem::ParticleStore store;
  store.reserve(radii.size());
  for (std::size_t c = 0; c < radii.size(); ++c) {
    const std::size_t index[3] = {c % nx, (c / nx) % ny, c / (nx * ny)};
    dem::ParticleInit q;
    q.id = c;
    q.radius = radii[c];
    q.position = in_cell(corner, index, pitch, r_max, radii[c], jitter);
    q.velocity = jitter.vector(p.random_velocity);
    store.add(q, p.params.density);
  }
  const double grid_height = static_cast<double>(n_layers) * pitch;
  const double plate_start = std::max(grid_height, size.z) + pitch;

  // The container: four side walls at the cavity's cross-section, the floor, and the plate above the grid.
  std::vector<dem::PlaneWall> walls = {
      {"x_min", {0, 0, 0}, {1, 0, 0}, {}, p.wall_friction},
      {"x_max", {size.x, 0, 0}, {-1, 0, 0}, {}, p.wall_friction},
      {"y_min", {0, 0, 0}, {0, 1, 0}, {}, p.wall_friction},
      {"y_max", {0, size.y, 0}, {0, -1, 0}, {}, p.wall_friction},
      {"floor", {0, 0, 0}, {0, 0, 1}, {}, -1.0},
      {"plate", {0, 0, plate_start}, {0, 0, -1}, {}, p.wall_friction},
  };
  dem::DemParams params = p.params;
  params.gravity = {0.0, 0.0, -p.gravity};
  dem::DemSystem system(params, std::move(store), std::move(walls));
  const double dt = params.dt;
  const double t_contact = shortest_contact_time(params.law, params.density, r_min);

  double mass = 0.0;
  for (double m : system.particles().mass) mass += m;
  const double weight = mass * p.gravity;
  const double energy_scale = weight * dist.d50;  // lifting every particle by one D50
  // At rest: little kinetic energy and, for the packing that is written, the walls carry the weight. The
  // kinetic energy alone is not enough there: an elastic oscillation of the whole bed between floor and plate
  // passes through zero velocity twice a period, with its largest force imbalance just then. The imbalance is
  // measured against the forces that hold the bed, weight plus plate force.
  auto at_rest = [&](bool in_equilibrium) {
    if (kinetic_energy(system.particles()) >= p.kinetic_energy_ratio * energy_scale) return false;
    if (!in_equilibrium) return true;
    double carried = 0.0;
    for (std::size_t w = 0; w < system.walls().size(); ++w) carried -= system.wall_force(w).z;
    return std::abs(carried - weight) < p.force_balance * (weight + std::abs(system.wall_force(kPlate).z));
  };
  auto steps_for = [dt](double duration) { return static_cast<std::int64_t>(std::ceil(duration / dt)); };
  constexpr std::int64_t kCheckEvery = 50;  // steps between checks of the kinetic energy and the overlaps

  PhaseRunner run(system, observer, p.max_time);
  PreparedPacking out;
  out.params = p;
  out.box_size = size;
  out.container_height = grid_height;

  // 1. Settling: no earlier than the free-fall time of the grid's top, then until the bed is at rest.
  const double fall_time = std::sqrt(2.0 * grid_height / p.gravity);
  const double relax_min = p.min_relaxation_time > 0.0 ? p.min_relaxation_time : 50.0 * t_contact;
  // Rough plan for the ETA: settling 1.5 fall times, a compression by 5 % of the cavity, relaxation.
  auto remaining_plan = [&](double settle_left, double compress_left) {
    return steps_for(std::max(settle_left, 0.0) + std::max(compress_left, 0.0) + 2.0 * relax_min);
  };
  const double compress_guess = 0.05 * size.z / p.compression_speed;
  while (true) {
    run.step(remaining_plan(std::max(1.5 * fall_time, 2.0 * system.time()) - system.time(), compress_guess));
    if (system.step_count() % kCheckEvery == 0 && system.time() >= fall_time && at_rest(false)) break;
  }
  out.settle_time = system.time();
  observer.on_phase_end(PackingPhase::settled, system);
  {
    const dem::ParticleStore& s = system.particles();
    out.settled_height = bed_surface_height(s.position, s.radius, size.x, size.y, pitch);
    out.settled_packing_density = particle_volume / (area * out.settled_height);
  }
  if (out.settled_height < size.z) {
    fail(
        "packing_density {}: below the density the bed settles into, {:.4f} (its surface lies at {:.4g} m, "
        "below the cavity length {:.4g} m). A looser bed settles with adhesion, preparation.surface_energy "
        "(now {} J/m^2), or a higher preparation.friction (now {}; little effect above 1); or fill the "
        "cavity "
        "uniformly at the target with preparation.method: fill; docs/prepare.md",
        p.packing_density, out.settled_packing_density, out.settled_height, size.z, params.law.surface_energy,
        params.law.friction);
  }

  // 2. Compression: the plate moves down to just above the highest particle within one step (nothing touches
  // it yet), then at the compression speed to the cavity's length, slowing down at the end.
  double highest = 0.0;
  for (dem::Index i = 0; i < system.particles().size(); ++i) {
    highest = std::max(highest, system.particles().position[i].z + system.particles().radius[i]);
  }
  const double approach = highest + 0.01 * r_min;
  const double t0 = system.time();
  const dem::WallMotion plate =
      compression_motion(t0, dt, plate_start, approach, size.z, p.compression_speed, p.deceleration_time);
  const double travel_time = plate.times.back() - t0 - dt;
  system.set_wall_motion(kPlate, plate);
  const double overlap_limit = p.max_overlap * dist.d50;
  const std::int64_t compression_steps = steps_for(dt + travel_time);
  for (std::int64_t s = 1; s <= compression_steps; ++s) {
    run.step(compression_steps - s + steps_for(2.0 * relax_min));
    if (s % kCheckEvery != 0 && s != compression_steps) continue;
    const double overlap = system.max_overlap();
    if (overlap > overlap_limit) {
      const double plate_z = system.walls()[kPlate].point_at(system.time()).z;
      fail(
          "packing_density {} is out of reach: with the plate at {:.4g} m (Phi {:.4f} between floor and "
          "plate) the largest overlap is {:.3g} m = {:.3g} D50, above preparation.max_overlap = {} D50: the "
          "bed is jammed. A denser packing needs a lower preparation.friction (now {}); docs/prepare.md",
          p.packing_density, plate_z, particle_volume / (area * plate_z), overlap, overlap / dist.d50,
          p.max_overlap, params.law.friction);
    }
  }
  out.compression_time = system.time() - t0;
  observer.on_phase_end(PackingPhase::compressed, system);

  // 3. Relaxation at the fixed plate, until the bed is at rest again.
  const double t1 = system.time();
  while (true) {
    // An open-ended phase: expect it to last as long again as it has so far, for the ETA.
    const double relaxed_so_far = system.time() - t1;
    run.step(steps_for(std::max(relax_min - relaxed_so_far, relaxed_so_far)) + kCheckEvery);
    if (system.step_count() % kCheckEvery == 0 && system.time() - t1 >= relax_min && at_rest(true)) break;
  }
  out.relaxation_time = system.time() - t1;
  observer.on_phase_end(PackingPhase::relaxed, system);

  extract_packing(system, p, run, out);
  return out;
}

}  // namespace pdamp::scenario
