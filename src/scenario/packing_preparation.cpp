#include "scenario/packing_preparation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>

#include "core/error.hpp"
#include "scenario/bed_cache.hpp"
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

/// The work of a whole preparation, shared by the bed's runner and every packing's (whose rests step copies
/// of the bed): steps and particle-steps done, so that one progress line moves forward through all the
/// phases, and its ETA weighs a step by its particles (the first rained layers cost little, the full bed
/// much).
struct WorkTally {
  std::int64_t steps = 0;
  double particle_steps = 0.0;
};

/// The preparation's checkpoints and stops (docs/reliability.md, "Restart and interruption"). A checkpoint is
/// written only after a step at which no phase loop checks anything (step_count % kSafeStepEvery == 1; the
/// loops check every 20 or 50 steps): the state it holds is then that at the top of a loop's iteration, which
/// a resumed preparation re-enters, and the loops' own variables are part of the state `state` writes.
class PrepCheckpoints {
 public:
  using clock = std::chrono::steady_clock;
  explicit PrepCheckpoints(const RunControl& control) : control_(control), last_(clock::now()) {}
  /// The writer of the whole preparation's state once a phase loop can be re-entered; empty before (and in
  /// the gas fill).
  std::function<void(ArchiveWriter&)> state;

  /// After step `step` of the preparation (the bed's or a packing's engine `system`).
  void after_step(const PrepPowder& system, std::int64_t step) {
    if (signal_ == 0 && control_.stop_requested) signal_ = control_.stop_requested(step);
    const bool can_write = state && control_.checkpoint;
    if (signal_ != 0 && !can_write) throw Interrupted(signal_, step, system.time(), false, kDuring);
    if (!can_write || system.step_count() % kSafeStepEvery != 1) return;
    bool due =
        (control_.checkpoint_every > 0 && step - last_step_ >= control_.checkpoint_every) ||
        (control_.checkpoint_wall_seconds > 0.0 &&
         std::chrono::duration<double>(clock::now() - last_).count() >= control_.checkpoint_wall_seconds);
    if (control_.on_any_rank) due = control_.on_any_rank(due);  // each rank's clock: one decision for all
    if (!due && signal_ == 0) return;
    control_.checkpoint(step, system.time(), state);
    last_step_ = step;
    last_ = clock::now();
    if (signal_ != 0) throw Interrupted(signal_, step, system.time(), true, kDuring);
  }
  /// Where a resumed preparation goes on from: the checkpoint interval counts from there, and the progress
  /// line's rate from the work this process does.
  void resumed_at(const WorkTally& tally) {
    last_step_ = steps_before_ = tally.steps;
    work_before_ = tally.particle_steps;
  }
  /// The progress report's wall time, steps and work before this process (Progress::steps_before).
  void set_segment(Progress& progress) const {
    progress.wall_seconds = std::chrono::duration<double>(clock::now() - segment_start_).count();
    progress.steps_before = steps_before_;
    progress.work_before = work_before_;
  }

 private:
  static constexpr const char* kDuring = "the packing preparation";
  const RunControl& control_;
  clock::time_point last_;
  clock::time_point segment_start_ = clock::now();
  std::int64_t last_step_ = 0, steps_before_ = 0;
  double work_before_ = 0.0;
  int signal_ = 0;
};

/// Drives the system step by step through the phases, with progress reports, the overall time limit and the
/// checkpoints.
class PhaseRunner {
 public:
  using clock = std::chrono::steady_clock;
  /// `start`: when the preparation began (a packing's runner continues the bed's clock, so that the progress
  /// line and the wall times run on).
  PhaseRunner(PrepPowder& system, DemObserver& observer, double max_time, WorkTally& tally,
              clock::time_point start = clock::now(), PrepCheckpoints* checkpoints = nullptr)
      : system_(system),
        observer_(observer),
        max_time_(max_time),
        tally_(tally),
        start_(start),
        checkpoints_(checkpoints) {}
  PrepCheckpoints* checkpoints() const { return checkpoints_; }
  clock::time_point start() const { return start_; }
  WorkTally& tally() { return tally_; }

  /// One step; `remaining_work` gives the particle-steps still expected after it, in every phase to come, for
  /// the progress line's ETA (asked only when a report is due). `extra_forces`, if given, adds forces between
  /// the engine's begin_step() and finish_step().
  template <typename RemainingWork>
  void step(const RemainingWork& remaining_work, const std::function<void()>& extra_forces = {}) {
    if (system_.time() + 0.5 * system_.params().dt > max_time_) {
      fail("the preparation did not finish within time.max_duration = {} s of simulated time", max_time_);
    }
    system_.begin_step();
    if (extra_forces) extra_forces();
    system_.finish_step();
    const double n = static_cast<double>(std::max<std::size_t>(system_.n_particles(), 1));
    ++tally_.steps;
    tally_.particle_steps += n;
    if (tally_.steps % 200 == 0) {
      const double rest = std::max(remaining_work(), n);
      Progress progress;
      progress.step = tally_.steps;
      progress.n_steps = tally_.steps + std::max<std::int64_t>(std::llround(rest / n), 1);
      progress.time = system_.time();
      progress.wall_seconds = seconds();
      progress.work_done = tally_.particle_steps;
      progress.work_total = tally_.particle_steps + rest;
      if (checkpoints_) checkpoints_->set_segment(progress);
      observer_.on_progress(progress);
    }
    if (checkpoints_) checkpoints_->after_step(system_, tally_.steps);
  }
  double seconds() const { return std::chrono::duration<double>(clock::now() - start_).count(); }

 private:
  PrepPowder& system_;
  DemObserver& observer_;
  double max_time_;
  WorkTally& tally_;
  clock::time_point start_;
  PrepCheckpoints* checkpoints_;
};

constexpr std::size_t kFloor = 4, kPlate = 5;  // wall indices of the container: four sides, floor, plate

/// The extraction (both methods): the particles of the box [0, cavity_size] between floor, plate and side
/// walls, at rest, and what describes them; then the check of the target's tolerance.
void extract_packing(const PrepPowder& system, const PackingParams& p, const PhaseRunner& run,
                     PreparedPacking& out) {
  const Vec3 size = p.cavity_size;
  const double area = size.x * size.y;
  const dem::SizeDistribution& dist = p.distribution;
  const double r_max = dist.largest_radius();
  const double box_volume = area * size.z;
  const std::vector<dem::ParticleRecord> all = system.gathered();
  out.packing_density = system.density_in_box(Vec3{}, size);
  out.max_overlap = system.max_overlap();
  const PairContacts pairs = system.pair_contacts();
  out.max_overlap_pair = pairs.max_overlap;
  out.mean_coordination = 2.0 * static_cast<double>(pairs.n_touching) / static_cast<double>(all.size());
  out.top_pressure = std::abs(system.wall_force(kPlate).z) / area;
  out.bottom_pressure = std::abs(system.wall_force(kFloor).z) / area;
  out.density_profile = system.density_profile(area, size.z, p.profile_slices);
  for (const dem::ParticleRecord& q : all) {
    const Vec3& x = q.position;
    PDAMP_REQUIRE(x.x > 0.0 && x.x < size.x && x.y > 0.0 && x.y < size.y && x.z > 0.0 && x.z < size.z,
                  "packing: particle {} at [{}, {}, {}] left the container", q.id, x.x, x.y, x.z);
    out.particles.push_back(dem::ParticleInit{q.id, x, {}, {}, q.radius, false});
  }
  std::sort(out.particles.begin(), out.particles.end(),
            [](const dem::ParticleInit& a, const dem::ParticleInit& b) { return a.id < b.id; });
  out.n_particles = out.particles.size();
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

std::vector<double> column_tops(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                                double size_x, double size_y, double cell) {
  const int nx = std::max(1, static_cast<int>(std::floor(size_x / cell)));
  const int ny = std::max(1, static_cast<int>(std::floor(size_y / cell)));
  std::vector<double> top(static_cast<std::size_t>(nx) * ny, 0.0);
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const int ix = std::clamp(static_cast<int>(std::floor(centres[i].x / size_x * nx)), 0, nx - 1);
    const int iy = std::clamp(static_cast<int>(std::floor(centres[i].y / size_y * ny)), 0, ny - 1);
    double& column = top[static_cast<std::size_t>(iy) * nx + ix];
    column = std::max(column, centres[i].z + radii[i]);
  }
  return top;
}

double bed_surface_height(const std::vector<Vec3>& centres, const std::vector<double>& radii, double size_x,
                          double size_y, double cell) {
  const std::vector<double> top = column_tops(centres, radii, size_x, size_y, cell);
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
                                   double speed, double deceleration_time, double z_reference) {
  if (std::isnan(z_reference)) z_reference = z_start;
  const double travel = z_approach - z_end;
  const double t_dec = std::min(deceleration_time, 2.0 * travel / speed);
  const double cruise_time = (travel - 0.5 * speed * t_dec) / speed;
  auto at = [z_reference](double z) { return Vec3{0.0, 0.0, z - z_reference}; };
  dem::WallMotion m;
  m.kind = dem::WallMotion::Kind::displacement_table;
  m.times = {t0, t0 + dt};
  m.displacements = {at(z_start), at(z_approach)};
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
PreparedPacking fill_packing(const PackingParams& p, PackingObserver& observer, const RunControl& control,
                             const PrepPowderMaker& maker) {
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
  const std::unique_ptr<PrepPowder> gas = maker.make(params, std::move(store), std::move(walls));
  PrepPowder& system = *gas;
  const double dt = params.dt;
  const auto n_steps = static_cast<std::int64_t>(std::ceil(p.fill_time / dt));
  const double overlap_limit = p.max_overlap * dist.d50;
  // The thermostat, on the half-step velocities at the new positions.
  const double t_contact = shortest_contact_time(params.law, params.density, r_min);
  const double coupling_time = 20.0 * t_contact;
  const double target = p.gas_velocity * p.gas_velocity;  // mean square of the initial random velocities
  const auto n_particles = static_cast<double>(system.n_particles());
  auto thermostat = [&] {
    const double rate = flow_rate(system.time() - 0.5 * dt);
    const double ratio = system.flow_fluctuation(rate, centre) / n_particles / target;
    if (!(ratio > 1.0)) return;
    system.add_flow_drag((ratio - 1.0) / coupling_time, rate, centre);
  };
  WorkTally tally;
  PrepCheckpoints stops(control);  // a stop without a checkpoint: the fill has none
  PhaseRunner run(system, observer, p.max_time, tally, std::chrono::steady_clock::now(), &stops);
  for (std::int64_t s = 1; s <= n_steps; ++s) {
    run.step([&] { return static_cast<double>(n_steps - s) * n_particles; }, thermostat);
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
  out.kinetic_energy = system.kinetic_energy();
  extract_packing(system, p, run, out);
  observer.on_packing(out, system);
  return out;
}

}  // namespace

namespace {

/// The translational kinetic energy at rest: below ratio x sum(m_i) g D50 (docs/prepare.md).
struct RestCriterion {
  double energy_scale = 0.0;  ///< sum(m_i) g D50 [J]
  double weight = 0.0;        ///< sum(m_i) g [N]
};

RestCriterion rest_criterion(const PrepPowder& system, const PackingParams& p) {
  const double mass = system.mass();
  return {mass * p.gravity * p.distribution.d50, mass * p.gravity};
}

/// At rest: little kinetic energy and, with `in_equilibrium`, the walls carry the weight to force_balance of
/// weight plus plate force. The kinetic energy alone is not enough there: an elastic oscillation of the
/// whole bed between floor and plate passes through zero velocity twice a period, with its largest force
/// imbalance just then.
bool at_rest(const PrepPowder& system, const PackingParams& p, bool in_equilibrium) {
  const RestCriterion rest = rest_criterion(system, p);
  if (system.kinetic_energy() >= p.kinetic_energy_ratio * rest.energy_scale) return false;
  if (!in_equilibrium) return true;
  double carried = 0.0;
  for (std::size_t w = 0; w < system.walls().size(); ++w) carried -= system.wall_force(w).z;
  return std::abs(carried - rest.weight) <
         p.force_balance * (rest.weight + std::abs(system.wall_force(kPlate).z));
}

/// The bed's state for the compression record.
CompressionRow bed_row(const PrepPowder& system, const PackingParams& p) {
  const Vec3 size = p.cavity_size;
  CompressionRow row;
  row.time = system.time();
  row.plate_height = system.walls()[kPlate].point_at(system.time()).z;
  row.packing_density = system.density_in_box(Vec3{}, size);
  row.plate_pressure = std::abs(system.wall_force(kPlate).z) / (size.x * size.y);
  const dem::ContactCensus census = system.contact_census();
  row.coordination = 2.0 * static_cast<double>(census.n_touching) /
                     std::max<double>(1.0, static_cast<double>(system.n_particles()));
  row.sliding_fraction = census.n_touching > 0
                             ? static_cast<double>(census.n_sliding) / static_cast<double>(census.n_touching)
                             : 0.0;
  row.max_overlap = census.max_overlap;
  row.kinetic_energy = system.kinetic_energy();
  return row;
}

/// The container of the settle protocol: four side walls at the cavity's cross-section (side_wall_friction),
/// the floor (the preparation's friction: a rattler on a frictionless floor would spin for ever), and the
/// plate at height plate_z.
std::vector<dem::PlaneWall> container_walls(const PackingParams& p, double plate_z) {
  const Vec3 size = p.cavity_size;
  return {
      {"x_min", {0, 0, 0}, {1, 0, 0}, {}, p.wall_friction},
      {"x_max", {size.x, 0, 0}, {-1, 0, 0}, {}, p.wall_friction},
      {"y_min", {0, 0, 0}, {0, 1, 0}, {}, p.wall_friction},
      {"y_max", {0, size.y, 0}, {0, -1, 0}, {}, p.wall_friction},
      {"floor", {0, 0, 0}, {0, 0, 1}, {}, -1.0},
      {"plate", {0, 0, plate_z}, {0, 0, -1}, {}, p.wall_friction},
  };
}

/// The grid of the cross-section: cells of pitch 2 r_max, centred.
struct LayerGrid {
  std::size_t nx = 0, ny = 0;
  double pitch = 0.0;
  Vec3 corner;
  std::size_t per_layer() const { return nx * ny; }
};

LayerGrid layer_grid(const PackingParams& p) {
  LayerGrid g;
  g.pitch = 2.0 * p.distribution.largest_radius();
  g.nx = static_cast<std::size_t>(std::floor(p.cavity_size.x / g.pitch));
  g.ny = static_cast<std::size_t>(std::floor(p.cavity_size.y / g.pitch));
  g.corner = {0.5 * (p.cavity_size.x - static_cast<double>(g.nx) * g.pitch),
              0.5 * (p.cavity_size.y - static_cast<double>(g.ny) * g.pitch), 0.0};
  return g;
}

/// Particles first .. last - 1 of `radii` on one layer of the grid with its cells' bottom at z_base, in the
/// cells given by `cells` (a permutation of the layer's cells), shifted at random inside their cells and
/// given the velocity `velocity` plus a random part.
std::vector<dem::ParticleInit> grid_layer(const LayerGrid& g, const std::vector<double>& radii,
                                          std::size_t first, std::size_t last, double z_base,
                                          const std::vector<std::size_t>& cells, Vec3 velocity,
                                          double random_velocity, double r_max, Jitter& jitter) {
  std::vector<dem::ParticleInit> layer;
  for (std::size_t c = first; c < last; ++c) {
    const std::size_t cell = cells[c - first];
    const std::size_t index[3] = {cell % g.nx, cell / g.nx, 0};
    dem::ParticleInit q;
    q.id = c;
    q.radius = radii[c];
    q.position = in_cell(Vec3{g.corner.x, g.corner.y, z_base}, index, g.pitch, r_max, radii[c], jitter);
    q.velocity = velocity + jitter.vector(random_velocity);
    layer.push_back(q);
  }
  return layer;
}

/// The particles of the grid deposition: the whole grid, layer by layer from the floor.
dem::ParticleStore whole_grid(const PackingParams& p, const LayerGrid& g, const std::vector<double>& radii,
                              Jitter& jitter) {
  const double r_max = p.distribution.largest_radius();
  dem::ParticleStore store;
  store.reserve(radii.size());
  for (std::size_t c = 0; c < radii.size(); ++c) {
    const std::size_t index[3] = {c % g.nx, (c / g.nx) % g.ny, c / g.per_layer()};
    dem::ParticleInit q;
    q.id = c;
    q.radius = radii[c];
    q.position = in_cell(g.corner, index, g.pitch, r_max, radii[c], jitter);
    q.velocity = jitter.vector(p.random_velocity);
    store.add(q, p.params.density);
  }
  return store;
}

/// Rain deposition: the layers after the first go in one after another, each at drop_height above the
/// highest point of the landed bed (particles slower than half the rain speed) as soon as every falling
/// particle lies below that height, moving down at rain_speed. `next`: the first particle not yet in (the
/// first layer's are in already). Returns once all are in.
void rain_layers(PrepPowder& system, const PackingParams& p, const LayerGrid& g,
                 const std::vector<double>& radii, Jitter& jitter, PhaseRunner& run, double plate_z,
                 const std::function<double()>& remaining, std::uint64_t& next) {
  const double r_max = p.distribution.largest_radius();
  const double drop = p.drop_height > 0.0 ? p.drop_height : 2.0 * r_max;
  const double landed_speed2 = 0.25 * p.rain_speed * p.rain_speed;
  std::vector<std::size_t> cells(g.per_layer());
  constexpr std::int64_t kCheckEvery = 20;
  static_assert(kSafeStepEvery % kCheckEvery == 0, "a checkpoint step must not be a check step");
  while (next < radii.size()) {
    run.step(remaining);
    if (system.step_count() % kCheckEvery != 0) continue;
    // The bed's highest landed point, and the highest point of what is still falling: the next layer goes in
    // once the falling particles are below drop_height over the bed.
    const RainTops tops = system.rain_tops(landed_speed2);
    const double z_base = tops.landed + drop;
    if (tops.falling >= z_base) continue;
    PDAMP_REQUIRE(
        z_base + 2.0 * g.pitch < plate_z,
        "packing: the rained bed reached the container's top at {:.4g} m (a looser bed than planned)",
        z_base);
    for (std::size_t c = 0; c < cells.size(); ++c) cells[c] = c;
    std::shuffle(cells.begin(), cells.end(), jitter.engine());
    const std::size_t last = std::min<std::size_t>(radii.size(), next + g.per_layer());
    system.add_particles(grid_layer(g, radii, next, last, z_base, cells, Vec3{0.0, 0.0, -p.rain_speed},
                                    p.random_velocity, r_max, jitter));
    next = last;
  }
}

/// What the progress line expects of a packing's closing and rest: their length [s] (the mean measured on the
/// packings before, or guessed), and the particle-steps of everything after this packing.
struct RestPlan {
  double rest_time = 0.0;
  double work_after = 0.0;
};

/// Where the settle protocol is, beyond its engines' states: what a checkpoint holds of the phase loops'
/// variables, and where a resumed preparation re-enters them.
struct ProtocolState {
  enum Stage : std::int32_t { kRain = 1, kSettle = 2, kCompress = 3 };
  std::int32_t stage = kRain;
  std::uint64_t rain_next = 0;  ///< the rain's next particle
  std::uint64_t k = 0;          ///< the targets whose packings are made
  double last_row_phi = -1.0;   ///< Phi of the compression record's last bed row
  /// The engine of the packing being made (a branch of the bed), or null; its phase and plan.
  PrepPowder* branch = nullptr;
  std::int32_t branch_resting = 0;  ///< 0 while the closing plate moves, 1 at rest
  double branch_t0 = 0.0;           ///< the closing's start [s]
  double branch_t1 = 0.0;           ///< the rest's start [s]
  RestPlan plan;
};

/// A packing's description (its particles are in its file); `p` gives a reader the rest of its params.
template <class Archive>
void archive_packing(Archive& a, PreparedPacking& r, const PackingParams& p) {
  double target = r.params.packing_density;
  a("prep.packing.target", target);
  if constexpr (Archive::kReading) {
    r.params = p;
    r.params.packing_density = target;
  }
  a("prep.packing.box_size", r.box_size), a("prep.packing.density", r.packing_density);
  a("prep.packing.max_overlap", r.max_overlap), a("prep.packing.max_overlap_pair", r.max_overlap_pair);
  a("prep.packing.settled_density", r.settled_packing_density);
  a("prep.packing.settled_height", r.settled_height), a("prep.packing.profile", r.density_profile);
  a("prep.packing.top_pressure", r.top_pressure), a("prep.packing.bottom_pressure", r.bottom_pressure);
  a("prep.packing.coordination", r.mean_coordination), a("prep.packing.settle_time", r.settle_time);
  a("prep.packing.compression_time", r.compression_time);
  a("prep.packing.relaxation_time", r.relaxation_time);
  a("prep.packing.container_height", r.container_height), a("prep.packing.n_steps", r.n_steps);
  a("prep.packing.wall_seconds", r.wall_seconds), a("prep.packing.sliding", r.sliding_fraction);
  a("prep.packing.kinetic_energy", r.kinetic_energy), a("prep.packing.n_particles", r.n_particles);
}

/// What the protocol has made so far and where its loops are, ahead of its engines in a checkpoint. Returns
/// whether a packing's engine follows the bed's.
template <class Archive>
bool archive_protocol(Archive& a, ProtocolState& st, Jitter& jitter, WorkTally& tally, double& wall_seconds,
                      PreparationResult& result, const PackingParams& p) {
  auto n_targets = static_cast<std::uint64_t>(p.target_list().size());
  a("prep.n_targets", n_targets);
  if constexpr (Archive::kReading) {
    if (n_targets != p.target_list().size())
      a.fail("a preparation of {} targets, this one has {}", n_targets, p.target_list().size());
  }
  a("prep.stage", st.stage), a("prep.rain_next", st.rain_next), a("prep.k", st.k);
  a("prep.last_row_phi", st.last_row_phi);
  std::uint8_t has_branch = st.branch != nullptr;
  a("prep.has_branch", has_branch);
  a("prep.branch_resting", st.branch_resting), a("prep.branch_t0", st.branch_t0);
  a("prep.branch_t1", st.branch_t1), a("prep.plan", st.plan);
  std::string rng;
  if constexpr (!Archive::kReading) {
    std::ostringstream text;
    text << jitter.engine();
    rng = text.str();
  }
  a("prep.rng", rng);
  if constexpr (Archive::kReading) {
    std::istringstream text(rng);
    text >> jitter.engine();
    if (!text) a.fail("field 'prep.rng' does not hold a random engine's state");
  }
  a("prep.tally", tally), a("prep.wall_seconds", wall_seconds);
  a("prep.compression", result.compression), a("prep.deposited_density", result.deposited_density);
  a("prep.deposited_box_density", result.deposited_box_density);
  a("prep.deposited_height", result.deposited_height);
  a("prep.deposited_coordination", result.deposited_coordination);
  a("prep.deposition_time", result.deposition_time);
  std::uint8_t from_cache = result.bed_from_cache;
  a("prep.bed_from_cache", from_cache);
  result.bed_from_cache = from_cache != 0;
  a("prep.deposited_profile", result.deposited_profile);
  auto n_packings = static_cast<std::uint64_t>(result.packings.size());
  a("prep.n_packings", n_packings);
  if constexpr (Archive::kReading) {
    if (n_packings > n_targets) a.fail("{} packings made of {} targets", n_packings, n_targets);
    result.packings.resize(n_packings);
  }
  for (PreparedPacking& made : result.packings) archive_packing(a, made, p);
  return has_branch != 0;
}

/// The packing of target k from a copy of the compressed bed: the lowest particles by centre holding the
/// target's volume are kept, a plate closes the box at z = L, and the packing relaxes there. `st` holds the
/// branch's phase and plan (st.plan is the caller's) while it runs; `resumed`, if not null, is the branch's
/// engine read from a checkpoint, which goes on where st says.
PreparedPacking close_and_relax(const PrepPowder& bed, const PackingParams& p, double target,
                                const PreparationResult& result, PackingObserver& observer,
                                PhaseRunner& bed_run, ProtocolState& st,
                                std::unique_ptr<PrepPowder> resumed) {
  const bool is_resumed = resumed != nullptr;
  const std::unique_ptr<PrepPowder> branch = is_resumed ? std::move(resumed) : bed.clone();
  PrepPowder& system = *branch;
  const Vec3 size = p.cavity_size;
  const double area = size.x * size.y;
  const dem::SizeDistribution& dist = p.distribution;
  const double dt = system.params().dt;
  const RestPlan& plan = st.plan;
  if (!is_resumed) {
    std::vector<ParticleHeight> order = system.heights();
    std::sort(order.begin(), order.end(), [](const ParticleHeight& a, const ParticleHeight& b) {
      return a.z != b.z ? a.z < b.z : a.id < b.id;
    });
    // The count whose volume is nearest to the target's.
    const double wanted = target * area * size.z;
    double volume = 0.0;
    std::size_t keep = 0;
    while (keep < order.size()) {
      const double v = sphere_volume(order[keep].radius);
      if (volume + v > wanted && volume + v - wanted > wanted - volume) break;
      volume += v;
      ++keep;
    }
    std::vector<std::uint64_t> removed;
    for (std::size_t k = keep; k < order.size(); ++k) removed.push_back(order[k].id);
    system.remove_particles(removed);
  }
  PackingParams pk = p;
  pk.packing_density = target;
  // The closing plate: from where the compression plate is now, down to just above the kept particles within
  // one step, then to z = L, slowing down to rest.
  if (!is_resumed) {
    st.branch_t0 = system.time();
    st.branch_resting = 0;
    const double z_plate = system.walls()[kPlate].point_at(st.branch_t0).z;
    const double z_top = system.highest_top();
    const double plate_ref = system.walls()[kPlate].point.z;
    system.set_wall_motion(
        kPlate,
        compression_motion(st.branch_t0, dt, z_plate, std::max(z_top, size.z) + 0.01 * dist.smallest_radius(),
                           size.z, p.compression_speed, p.deceleration_time, plate_ref));
  }
  const double t0 = st.branch_t0;
  st.branch = &system;  // from here on in the checkpoints
  PhaseRunner run(system, observer, p.max_time, bed_run.tally(), bed_run.start(), bed_run.checkpoints());
  const auto n_kept = static_cast<double>(system.n_particles());
  const double t_contact =
      shortest_contact_time(system.params().law, system.params().density, dist.smallest_radius());
  const double relax_min = p.min_relaxation_time > 0.0 ? p.min_relaxation_time : 50.0 * t_contact;
  const double t_stop = system.walls()[kPlate].motion.times.back();
  const double overlap_limit = p.max_overlap * dist.d50;
  constexpr std::int64_t kCheckEvery = 50;
  static_assert(kSafeStepEvery % kCheckEvery == 0, "a checkpoint step must not be a check step");
  auto steps_for = [dt](double duration) {
    return static_cast<std::int64_t>(std::ceil(std::max(0.0, duration) / dt));
  };
  while (!st.branch_resting && system.time() < t_stop) {
    run.step([&] {
      return n_kept * steps_for(std::max(t_stop + relax_min, t0 + plan.rest_time) - system.time()) +
             plan.work_after;
    });
    if (system.step_count() % kCheckEvery == 0 && system.max_overlap() > overlap_limit) {
      fail(
          "packing_density {}: closing the box at z = {:.4g} m the largest overlap reached {:.3g} m = {:.3g} "
          "D50, above preparation.max_overlap = {} D50",
          target, size.z, system.max_overlap(), system.max_overlap() / dist.d50, p.max_overlap);
    }
  }
  // The closed box rests with the deposition's law if so asked: the plate closed it with the compression's.
  // Gravity comes back at once, or along the ramp (PackingParams::gravity_ramp), set every kRampEvery steps
  // from the time since the rest began, so that a resumed rest sets what the uninterrupted one did.
  const bool ramp = !p.compression_gravity && p.gravity_ramp > 0.0;
  constexpr std::int64_t kRampEvery = 10;
  static_assert(kSafeStepEvery % kRampEvery == 0, "a checkpoint step must be a ramp step");
  auto ramp_gravity = [&](double since) {
    const double s = since >= p.gravity_ramp ? 1.0 : 0.5 * (1.0 - std::cos(kPi * since / p.gravity_ramp));
    system.set_gravity(Vec3{0.0, 0.0, -s * p.gravity});
  };
  if (!st.branch_resting) {
    if (p.relax_with_deposition_law) system.set_contact_law(p.params.law);
    if (!p.compression_gravity && !ramp) system.set_gravity(Vec3{0.0, 0.0, -p.gravity});
    st.branch_t1 = system.time();
    st.branch_resting = 1;
  }
  const double t1 = st.branch_t1;
  const double rest_min = ramp ? std::max(relax_min, p.gravity_ramp) : relax_min;
  while (true) {
    const double so_far = system.time() - t1;
    if (ramp && so_far <= p.gravity_ramp + kRampEvery * dt && system.step_count() % kRampEvery == 0)
      ramp_gravity(so_far);
    run.step([&] {
      return n_kept *
                 (steps_for(std::max(t1 + rest_min, t0 + plan.rest_time) - system.time()) + kCheckEvery) +
             plan.work_after;
    });
    if (system.step_count() % kCheckEvery != 0) continue;
    if (system.time() - t1 >= rest_min && at_rest(system, p, true)) break;
    if (so_far > p.max_relaxation_time) {
      fail(
          "packing_density {}: the closed box did not come to rest within "
          "preparation.max_relaxation_time = {} s (kinetic energy {:.3g} J, at rest below {:.3g} J; plate "
          "pressure {:.4g} Pa): the {} law does not hold this density at rest, it creeps, or it needs a "
          "longer preparation.max_relaxation_time; docs/prepare.md",
          target, p.max_relaxation_time, system.kinetic_energy(),
          p.kinetic_energy_ratio * rest_criterion(system, p).energy_scale,
          std::abs(system.wall_force(kPlate).z) / area,
          p.relax_with_deposition_law ? "deposition's" : "compression's");
    }
  }
  PreparedPacking out;
  out.params = pk;
  out.box_size = size;
  out.settled_packing_density = result.deposited_density;
  out.settled_height = result.deposited_height;
  out.settle_time = result.deposition_time;
  out.compression_time = t0 - result.deposition_time;
  out.relaxation_time = system.time() - t0;
  out.container_height = bed.walls()[kPlate].point.z;
  const dem::ContactCensus census = system.contact_census();
  out.sliding_fraction =
      census.n_touching > 0 ? static_cast<double>(census.n_sliding) / census.n_touching : 0.0;
  out.kinetic_energy = system.kinetic_energy();
  extract_packing(system, pk, run, out);
  out.n_steps = system.step_count();
  st.branch = nullptr;  // a checkpoint from here on is the bed's alone
  observer.on_phase_end(PackingPhase::relaxed, system);
  observer.on_packing(out, system);
  return out;
}

/// docs/model.md's procedure for every target (the header): deposition, compression, a closed box per target.
PreparationResult settle_and_compress(const PackingParams& p, PackingObserver& observer,
                                      const RunControl& control, const PrepPowderMaker& maker) {
  const dem::SizeDistribution& dist = p.distribution;
  const double r_min = dist.smallest_radius();
  const double r_max = dist.largest_radius();
  const Vec3 size = p.cavity_size;
  const double area = size.x * size.y;
  const std::vector<double> targets = p.target_list();
  const double headroom = p.headroom > 0.0 ? p.headroom : 5.0 * dist.d50;
  PDAMP_REQUIRE(p.gravity > 0.0, "packing: gravity {} must be > 0 to settle the bed", p.gravity);

  // The powder of the densest target's bed, L + headroom high at that density.
  const double bed_target = std::isnan(p.bed_target) ? targets.back() : p.bed_target;
  PDAMP_REQUIRE(bed_target >= targets.back() && bed_target < 1.0,
                "packing: bed_target {} must lie in [{}, 1), the densest target", bed_target, targets.back());
  const std::vector<double> radii = radii_for_volume(dist, p.seed, bed_target * area * (size.z + headroom));
  double particle_volume = 0.0;
  for (double r : radii) particle_volume += sphere_volume(r);
  const LayerGrid grid = layer_grid(p);
  const std::size_t n_layers = (radii.size() + grid.per_layer() - 1) / grid.per_layer();
  const double grid_height = static_cast<double>(n_layers) * grid.pitch;
  // Above the grid, or for rain above a bed of density 0.25 (looser than any deposited bed).
  const double plate_start = (p.deposition == DepositionMethod::grid ? std::max(grid_height, size.z)
                                                                     : particle_volume / (0.25 * area)) +
                             grid.pitch;

  // A deposition at its own stiffness may come from the bed cache (docs/prepare.md, "The bed cache").
  const bool cache_bed = !p.bed_cache_dir.empty() && p.deposition_differs();
  const std::string bed_key = cache_bed ? deposition_key(p) : std::string();
  const std::string bed_path =
      cache_bed ? (std::filesystem::path(p.bed_cache_dir) / bed_file_name(bed_key)).string() : std::string();
  // A checkpoint's state (docs/reliability.md, "Restart and interruption"): where the loops are, what is
  // made, the bed's engine and that of the packing being made.
  ProtocolState st;
  WorkTally tally;
  PreparationResult result;
  Jitter jitter(p.seed);
  double wall_before = 0.0;
  std::unique_ptr<PrepPowder> resumed_bed, resumed_branch;
  if (control.resume) {
    ArchiveReader& a = *control.resume;
    std::int64_t step = 0;
    archive_run_header(a, RunKind::kPreparation, 0, step);
    const bool has_branch = archive_protocol(a, st, jitter, tally, wall_before, result, p);
    resumed_bed = maker.read(a, p.params, container_walls(p, plate_start));
    if (has_branch) resumed_branch = maker.read(a, p.params, container_walls(p, plate_start));
    if (control.on_resumed) control.on_resumed();
    observer.on_resumed(result);
  }

  dem::ParticleStore store;
  dem::ContactState saved_contacts;
  bool from_cache =
      resumed_bed ? result.bed_from_cache : cache_bed && load_bed(bed_path, bed_key, store, saved_contacts);
  if (!resumed_bed && cache_bed) {
    // Every rank reads the file: the bed comes from the cache only if all found it (a cache on each node's
    // own disk may hold it on some only).
    from_cache = maker.on_every_rank(from_cache);
    if (!from_cache) store = dem::ParticleStore{}, saved_contacts = dem::ContactState{};
  }

  if (resumed_bed) {
    // The engine comes from the checkpoint.
  } else if (from_cache) {
    // The saved bed's particles, in the order its engine had them.
  } else if (p.deposition == DepositionMethod::grid) {
    store = whole_grid(p, grid, radii, jitter);
  } else {
    std::vector<std::size_t> cells(grid.per_layer());
    for (std::size_t c = 0; c < cells.size(); ++c) cells[c] = c;
    std::shuffle(cells.begin(), cells.end(), jitter.engine());
    st.rain_next = std::min(radii.size(), grid.per_layer());
    for (const dem::ParticleInit& q :
         grid_layer(grid, radii, 0, st.rain_next, 0.0, cells, Vec3{0.0, 0.0, -p.rain_speed},
                    p.random_velocity, r_max, jitter))
      store.add(q, p.params.density);
  }
  dem::DemParams params = p.params;
  params.gravity = {0.0, 0.0, -p.gravity};
  params.law = p.deposition_law();
  if (p.deposition_dt > 0.0) params.dt = p.deposition_dt;
  const std::unique_ptr<PrepPowder> bed =
      resumed_bed ? std::move(resumed_bed)
      : from_cache
          ? maker.make_restored(params, std::move(store), container_walls(p, plate_start), saved_contacts)
          : maker.make(params, std::move(store), container_walls(p, plate_start));
  PrepPowder& system = *bed;
  // Steps ahead at the step the system takes now (the deposition's, then the compression's).
  auto steps_for = [&system](double duration) {
    return static_cast<std::int64_t>(std::ceil(std::max(0.0, duration) / system.params().dt));
  };
  const double t_contact = shortest_contact_time(p.params.law, params.density, r_min);
  constexpr std::int64_t kCheckEvery = 50;  // steps between checks of the kinetic energy and the overlaps
  static_assert(kSafeStepEvery % kCheckEvery == 0, "a checkpoint step must not be a check step");

  PrepCheckpoints checkpoints(control);
  checkpoints.resumed_at(tally);
  PhaseRunner run(
      system, observer, p.max_time, tally,
      std::chrono::steady_clock::now() - std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                             std::chrono::duration<double>(wall_before)),
      &checkpoints);
  checkpoints.state = [&](ArchiveWriter& a) {
    std::int64_t step = tally.steps;
    archive_run_header(a, RunKind::kPreparation, 0, step);
    double wall = run.seconds();
    archive_protocol(a, st, jitter, tally, wall, result, p);
    system.write_state(a);
    if (st.branch) st.branch->write_state(a);
  };

  // The work still ahead, for the progress line's ETA (particle-steps): the compression from plate height
  // plate_z to the last target's (about (L + headroom)(1 + closing strain), where the bed below the closing
  // height holds the last target's volume), and the closing and rest of each target from k on, as long as
  // the mean of the packings made so far (before the first, a quarter of max_relaxation_time, or the shortest
  // rest's guess if longer: the rests of the paper's cavity take 0.13 to 0.36 s of the protocol's 1 s,
  // docs/prepare.md).
  const auto n_total = static_cast<double>(radii.size());
  const double mean_particle_volume = particle_volume / n_total;
  const double relax_guess =
      2.0 * (p.min_relaxation_time > 0.0 ? p.min_relaxation_time : 50.0 * t_contact) + 0.03;
  const double last_plate = (size.z + headroom) * (1.0 + p.closing_strain);
  auto rest_estimate = [&] {
    if (result.packings.empty()) return std::max(relax_guess, 0.25 * p.max_relaxation_time);
    double sum = 0.0;
    for (const PreparedPacking& made : result.packings) sum += made.relaxation_time;
    return sum / static_cast<double>(result.packings.size());
  };
  auto work_ahead = [&](std::size_t k_from, double plate_z) {
    double work = n_total * steps_for((plate_z - last_plate) / p.compression_speed);
    const auto rest_steps = static_cast<double>(steps_for(rest_estimate()));
    for (std::size_t j = k_from; j < targets.size(); ++j)
      work += std::min(n_total, targets[j] * area * size.z / mean_particle_volume) * rest_steps;
    return work;
  };

  // 1. Deposition, then rest: for the grid no earlier than the free-fall time of its top.
  const double fall_time = std::sqrt(2.0 * grid_height / p.gravity);
  const double expected_bed = particle_volume / (0.5 * area);
  if (p.deposition == DepositionMethod::rain && !from_cache && st.stage == ProtocolState::kRain) {
    const double rain_time = static_cast<double>(n_layers) * grid.pitch / p.rain_speed;
    // The particles in the container grow about linearly during the rain.
    rain_layers(
        system, p, grid, radii, jitter, run, plate_start,
        [&] {
          const double falling = 0.5 * (static_cast<double>(system.n_particles()) + n_total);
          return falling * steps_for(rain_time - system.time()) + work_ahead(0, expected_bed);
        },
        st.rain_next);
  }
  if (st.stage == ProtocolState::kRain) st.stage = ProtocolState::kSettle;
  const double min_settle = p.deposition == DepositionMethod::grid ? fall_time : 0.0;
  while (!from_cache && st.stage == ProtocolState::kSettle) {
    // The rest after the deposition: for the grid about half its fall time more; past that, a fifth longer
    // than so far.
    run.step([&] {
      return n_total * steps_for(std::max(1.5 * min_settle, 1.2 * system.time()) - system.time()) +
             work_ahead(0, expected_bed);
    });
    if (system.step_count() % kCheckEvery == 0 && system.time() >= min_settle && at_rest(system, p, false))
      break;
  }
  // The deposited bed; once the compression runs, a checkpoint's resume goes on from there.
  const double z_end = size.z + 0.5 * headroom;
  if (st.stage != ProtocolState::kCompress) {
    if (cache_bed && !from_cache) {
      std::filesystem::create_directories(p.bed_cache_dir);
      system.save_bed(bed_path, bed_key);
    }
    result.deposition_time = system.time();
    result.bed_from_cache = from_cache;
    observer.on_phase_end(PackingPhase::settled, system);
    result.deposited_height = system.surface_height(size.x, size.y, grid.pitch);
    result.deposited_density = particle_volume / (area * result.deposited_height);
    result.deposited_box_density = system.density_in_box(Vec3{}, size);
    result.deposited_profile = system.density_profile(area, result.deposited_height, p.profile_slices);
    result.deposited_coordination = bed_row(system, p).coordination;
    if (result.deposited_box_density > targets.front() - 0.5 * p.tolerance) {
      fail(
          "packing_density {}: below the density the bed settles into, {:.4f} in the cavity's box (the bed: "
          "{:.4f}, surface at {:.4g} m). A looser bed settles with adhesion, preparation.surface_energy (now "
          "{} "
          "J/m^2), with rolling resistance, preparation.rolling_friction (now {}), or by rain, "
          "preparation.deposition: rain; or fill the cavity uniformly at the target with preparation.method: "
          "fill; docs/prepare.md",
          targets.front(), result.deposited_box_density, result.deposited_density, result.deposited_height,
          params.law.surface_energy, params.law.rolling_friction);
    }

    // 2. Compression: the plate drops to just above the highest particle within one step, then moves down at
    // the compression speed; it would stop L + headroom / 2 above the floor, but the last target comes first.
    const double t0 = system.time();
    const double approach = system.highest_top() + 0.01 * r_min;
    PDAMP_REQUIRE(approach > z_end,
                  "packing: the deposited bed's top {:.4g} m lies below the cavity's length "
                  "plus half the headroom, {:.4g} m",
                  approach, z_end);
    // From here on the powder's stiffness and dt (the deposition's may differ).
    system.set_stiffness(p.params.law.normal_stiffness, p.params.law.tangential_stiffness, p.params.dt);
    system.set_wall_motion(
        kPlate, compression_motion(t0, p.params.dt, plate_start, approach, z_end, p.compression_speed, 0.0));
    system.set_contact_law(p.compression_law());
    if (!p.compression_gravity) system.set_gravity(Vec3{});
    st.stage = ProtocolState::kCompress;
  }
  const double t_end = system.walls()[kPlate].motion.times.back();
  const double overlap_limit = p.max_overlap * dist.d50;
  std::uint64_t& k = st.k;
  const double closing_height = size.z * (1.0 + p.closing_strain);
  auto phi_of_box = [&] { return system.density_in_box(Vec3{}, size); };
  // The volume of the particles that a packing taken now would keep: those below the closing's height.
  auto volume_below = [&] { return system.volume_below(closing_height); };
  // The packings of every target whose volume the bed below the closing height holds; the first goes on from
  // `branch` when a checkpoint held it.
  auto take_packings = [&](double below, std::unique_ptr<PrepPowder> branch) {
    while (k < targets.size() && (branch || below >= targets[k] * area * size.z)) {
      if (!branch) {
        observer.on_phase_end(PackingPhase::compressed, system);
        st.plan =
            RestPlan{rest_estimate(), work_ahead(k + 1, system.walls()[kPlate].point_at(system.time()).z)};
      }
      result.packings.push_back(
          close_and_relax(system, p, targets[k], result, observer, run, st, std::move(branch)));
      branch = nullptr;
      CompressionRow row;
      const PreparedPacking& made = result.packings.back();
      row.time = system.time();
      row.plate_height = size.z;
      row.packing_density = made.packing_density;
      row.plate_pressure = made.top_pressure;
      row.coordination = made.mean_coordination;
      row.sliding_fraction = made.sliding_fraction;
      row.max_overlap = made.max_overlap_pair;
      row.kinetic_energy = made.kinetic_energy;
      row.packing = static_cast<int>(k);
      result.compression.push_back(row);
      ++k;
    }
    if (k < targets.size() && system.time() >= t_end) {
      fail(
          "packing_density {} is out of reach: the plate reached {:.4g} m with Phi {:.4f} in the cavity's "
          "box "
          "(a taller bed, preparation.headroom, or a denser deposition)",
          targets[k], z_end, phi_of_box());
    }
  };
  if (resumed_branch) take_packings(volume_below(), std::move(resumed_branch));
  while (k < targets.size()) {
    run.step([&] { return work_ahead(k, system.walls()[kPlate].point_at(system.time()).z); });
    if (system.step_count() % kCheckEvery != 0) continue;
    const double overlap = system.max_overlap();
    const double phi = phi_of_box();
    const double below = volume_below();
    if (overlap > overlap_limit) {
      fail(
          "packing_density {} is out of reach: with the plate at {:.4g} m (Phi {:.4f} in the cavity's box) "
          "the "
          "largest overlap is {:.3g} m = {:.3g} D50, above preparation.max_overlap = {} D50: the bed is "
          "jammed. A denser packing needs a lower preparation.compression.friction (now {}) or less rolling "
          "resistance, preparation.compression.rolling_friction (now {}); docs/prepare.md",
          targets[k], system.walls()[kPlate].point_at(system.time()).z, phi, overlap, overlap / dist.d50,
          p.max_overlap, system.params().law.friction, system.params().law.rolling_friction);
    }
    if (phi - st.last_row_phi >= 0.001 || below >= targets[k] * area * size.z) {
      result.compression.push_back(bed_row(system, p));
      st.last_row_phi = phi;
    }
    take_packings(below, nullptr);
  }
  result.n_steps = system.step_count();
  result.wall_seconds = run.seconds();
  return result;
}

}  // namespace

PreparationResult prepare_packings(const PackingParams& p, PackingObserver& observer,
                                   const RunControl& control) {
  return prepare_packings(p, observer, control, EnginePowderMaker{});
}

PreparationResult prepare_packings(const PackingParams& p, PackingObserver& observer,
                                   const RunControl& control, const PrepPowderMaker& maker) {
  const dem::SizeDistribution& dist = p.distribution;
  const double pitch = 2.0 * dist.largest_radius();
  const Vec3 size = p.cavity_size;
  PDAMP_REQUIRE(size.x >= pitch && size.y >= pitch && size.z >= pitch,
                "packing: the cavity {} x {} x {} m is narrower than the largest particle ({} m)", size.x,
                size.y, size.z, pitch);
  const std::vector<double> targets = p.target_list();
  PDAMP_REQUIRE(!targets.empty(), "packing: no target density");
  for (std::size_t k = 0; k < targets.size(); ++k) {
    PDAMP_REQUIRE(targets[k] > 0.0 && targets[k] < 1.0, "packing: density {} outside (0, 1)", targets[k]);
    PDAMP_REQUIRE(k == 0 || targets[k] > targets[k - 1], "packing: the targets must ascend ({} after {})",
                  targets[k], targets[k - 1]);
  }
  if (p.method == PackingMethod::settle) return settle_and_compress(p, observer, control, maker);
  PDAMP_REQUIRE(!control.resume, "packing: the gas fill has no checkpoints to go on from");
  PreparationResult result;
  for (double target : targets) {
    PackingParams one = p;
    one.packing_density = target;
    one.targets.clear();
    result.packings.push_back(fill_packing(one, observer, control, maker));
    result.n_steps += result.packings.back().n_steps;
    result.wall_seconds += result.packings.back().wall_seconds;
  }
  return result;
}

PreparedPacking prepare_packing(const PackingParams& p, PackingObserver& observer) {
  PackingParams one = p;
  one.targets.clear();
  return prepare_packings(one, observer).packings.front();
}

}  // namespace pdamp::scenario
