#include "scenario/prep/runner.hpp"

#include <algorithm>
#include <cmath>

namespace pdamp::scenario::prep {

Vec3 in_cell(const Vec3& corner, const std::size_t index[3], double pitch, double r_max, double r,
             Jitter& jitter) {
  Vec3 x;
  for (int k = 0; k < 3; ++k)
    x[k] = corner[k] + (static_cast<double>(index[k]) + 0.5) * pitch + jitter(r_max - r);
  return x;
}

void PrepCheckpoints::after_step(const PrepPowder& system, std::int64_t step) {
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

void PhaseRunner::report(double rest, double n) {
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

RestCriterion rest_criterion(const PrepPowder& system, const PackingParams& p) {
  const double mass = system.mass();
  return {mass * p.gravity * p.distribution.d50, mass * p.gravity};
}

bool at_rest(const PrepPowder& system, const PackingParams& p, bool in_equilibrium) {
  const RestCriterion rest = rest_criterion(system, p);
  if (system.kinetic_energy() >= p.kinetic_energy_ratio * rest.energy_scale) return false;
  if (!in_equilibrium) return true;
  double carried = 0.0;
  for (std::size_t w = 0; w < system.walls().size(); ++w) carried -= system.wall_force(w).z;
  return std::abs(carried - rest.weight) <
         p.force_balance * (rest.weight + std::abs(system.wall_force(kPlate).z));
}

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
        "cavity only in steps of one particle's volume, {:.3g} of it)",
        p.packing_density, out.packing_density, p.tolerance, sphere_volume(r_max) / box_volume);
  }
}

}  // namespace pdamp::scenario::prep
