#include "scenario/dem_case.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "dem/contact_theory.hpp"
#include "dem/distributed_system.hpp"

namespace pdamp::scenario {

std::int64_t step_count(double duration, double dt) {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(duration / dt)));
}

std::int64_t output_every(double interval, double dt, std::int64_t n_steps) {
  return interval > 0.0 ? std::max<std::int64_t>(1, std::llround(interval / dt)) : n_steps;
}

dem::DemParams paper_powder_params() {
  dem::DemParams params;
  params.law.normal_stiffness = 5642.0;
  params.law.tangential_stiffness = dem::tangential_stiffness_from_poisson(5642.0, 0.27);
  params.law.damping_factor = dem::damping_factor_from_restitution(0.4);
  params.law.friction = 0.4;
  params.density = 8000.0;
  params.dt = 2.5e-6;
  params.skin = 0.2 * 0.353414e-3;
  params.gravity = {0, 0, -9.81};
  return params;
}

double shortest_contact_time(const dem::ContactLaw& law, double density, double r_min) {
  const double m = 4.0 / 3.0 * std::numbers::pi * density * r_min * r_min * r_min;
  // Critical damping (e = 0) has no finite zero crossing in this form; use the undamped half period then.
  const double beta = std::min(law.damping_factor, 1.4);
  return dem::head_on_impact(law.normal_stiffness, 0.5 * m, beta).contact_duration;
}

void stop_if_not_finite(const dem::ParticleStore& particles, std::int64_t step, double time,
                        const std::function<int()>& last_snapshot) {
  const dem::Index bad = dem::first_non_finite(particles);
  if (bad == particles.size()) return;
  const int snapshot = last_snapshot();
  const Vec3 x = particles.position[bad], v = particles.velocity[bad], w = particles.angular_velocity[bad];
  throw Error(fmt::format(
      "the state is not finite at step {} (t = {:.6g} s): particle {} has position ({}, {}, {}) m, velocity "
      "({}, {}, {}) m/s, angular velocity ({}, {}, {}) 1/s; snapshot {} holds the state. A time step too "
      "long "
      "for the contacts, or an input value far out of range, does this",
      step, time, particles.id[bad], x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z, snapshot));
}

DemRunResult run_dem_case(const DemCase& dem_case, DemObserver& observer, const RunControl& control) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  dem::ParticleStore store;
  store.reserve(dem_case.particles.size());
  for (const dem::ParticleInit& p : dem_case.particles) store.add(p, dem_case.params.density);
  dem::DemSystem system(dem_case.params, std::move(store), dem_case.walls);
  const EngineView view(system);

  const double dt = dem_case.params.dt;
  const std::int64_t n_steps = step_count(dem_case.duration, dt);
  const std::int64_t series_every = output_every(dem_case.series_interval, dt, n_steps);
  const std::int64_t snapshot_every = output_every(dem_case.snapshot_interval, dt, n_steps);
  DemRunResult result;
  int snapshot = 0;
  std::int64_t first_step = 1;
  double wall_before = 0.0;
  result.max_overlap_run = system.max_overlap();
  auto archive_run = [&](auto& a, std::int64_t& step) {
    archive_run_header(a, RunKind::kDem, n_steps, step);
    a("run.snapshot", snapshot);
    a("run.wall_before", wall_before), a("run.max_overlap", result.max_overlap_run);
  };
  auto seconds = [&]() { return std::chrono::duration<double>(clock::now() - start).count(); };
  if (control.resume) {
    ArchiveReader& a = *control.resume;
    std::int64_t step = 0;
    archive_run(a, step);
    observer.resume_output(a);
    system.archive_state(a);
    if (control.on_resumed) control.on_resumed();
    first_step = step + 1;
    result.resumed_from_step = step;
  } else {
    observer.on_series(view);
    observer.on_snapshot(view, snapshot++);
  }
  for (std::int64_t s = first_step; s <= n_steps; ++s) {
    system.step();
    stop_if_not_finite(system.particles(), s, system.time(), [&] {
      observer.on_series(view);
      observer.on_snapshot(view, snapshot);
      return snapshot++;
    });
    result.max_overlap_run = std::max(result.max_overlap_run, system.max_overlap_evaluated());
    if (s % series_every == 0 || s == n_steps) observer.on_series(view);
    if (s % snapshot_every == 0 || s == n_steps) observer.on_snapshot(view, snapshot++);
    if (s % 200 == 0 || s == n_steps)
      observer.on_progress({s, n_steps, system.time(), seconds(), 0.0, 0.0, first_step - 1});
    control.after_step(s, n_steps, system.time(), [&](ArchiveWriter& a) {
      // The checkpoint's wall time is that of every segment so far.
      const double elapsed = seconds();
      wall_before += elapsed;
      std::int64_t step = s;
      archive_run(a, step);
      wall_before -= elapsed;
      observer.save_output(a);
      system.archive_state(a);
    });
  }
  result.n_steps = n_steps;
  result.wall_seconds = seconds() + wall_before;
  result.final_energy = system.energy();
  result.max_overlap = system.max_overlap();
  result.n_list_builds = system.n_list_builds();
  result.n_particles = system.particles().size();
  result.n_contacts = system.n_touching_contacts();
  return result;
}

namespace {

/// A decomposed powder as its observer sees it, built on every rank at once (it reduces and gathers): the
/// ledger and the wall forces of the whole powder, and as particles either this rank's own (a snapshot's
/// piece, with their whole contact counts) or the traced ones of every rank (a series row).
class RankView final : public PowderView {
 public:
  enum class Particles { kOwned, kTraced };
  RankView(const dem::DistributedDem& powder, Particles which, const std::vector<std::uint64_t>& traced_ids)
      : time_(powder.time()), walls_(powder.engine().walls()), energy_(powder.energy()) {
    for (std::size_t w = 0; w < walls_.size(); ++w) wall_forces_.push_back(powder.wall_force(w));
    if (which == Particles::kOwned) {
      particles_ = powder.owned_particles();
      counts_ = powder.owned_contact_counts();
    } else {
      for (const dem::ParticleRecord& r : powder.gather(traced_ids)) dem::append_particle(particles_, r);
      counts_.assign(particles_.size(), 0);
    }
  }
  double time() const override { return time_; }
  const std::vector<dem::PlaneWall>& walls() const override { return walls_; }
  const dem::ParticleStore& particles() const override { return particles_; }
  dem::EnergyLedger energy() const override { return energy_; }
  Vec3 wall_force(std::size_t w) const override { return wall_forces_[w]; }
  std::vector<int> contact_counts() const override { return counts_; }

 private:
  double time_;
  std::vector<dem::PlaneWall> walls_;
  dem::EnergyLedger energy_;
  std::vector<Vec3> wall_forces_;
  dem::ParticleStore particles_;
  std::vector<int> counts_;
};

}  // namespace

DemRunResult run_dem_case_on_ranks(const Communicator& comm, const DemCase& dem_case, DemObserver& observer,
                                   const std::vector<std::uint64_t>& traced_ids, const RunControl& control) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const bool root = comm.rank() == 0;
  dem::ParticleStore share;
  for (std::size_t k = 0; k < dem_case.particles.size(); ++k) {
    if (static_cast<int>(k % static_cast<std::size_t>(comm.size())) == comm.rank()) {
      share.add(dem_case.particles[k], dem_case.params.density);
    }
  }
  dem::DistributedDem powder(comm, dem_case.params, share, dem_case.walls);

  const double dt = dem_case.params.dt;
  const std::int64_t n_steps = step_count(dem_case.duration, dt);
  const std::int64_t series_every = output_every(dem_case.series_interval, dt, n_steps),
                     snapshot_every = output_every(dem_case.snapshot_interval, dt, n_steps);
  int snapshot = 0;
  // Both views are collective: every rank builds them at the same steps.
  auto report = [&](bool series, bool snap) {
    if (series) {
      const RankView view(powder, RankView::Particles::kTraced, traced_ids);
      if (root) observer.on_series(view);
    }
    if (snap) observer.on_snapshot(RankView(powder, RankView::Particles::kOwned, {}), snapshot);
  };
  double max_overlap = powder.engine().max_overlap();
  double wall_before = 0.0;
  std::int64_t first_step = 1;
  // Each rank's checkpoint: the loop's state, rank 0's output, this rank's powder.
  auto archive_run = [&](auto& a, std::int64_t& step) {
    archive_run_header(a, RunKind::kDem, n_steps, step);
    a("run.snapshot", snapshot);
    a("run.wall_before", wall_before), a("run.max_overlap", max_overlap);
  };
  DemRunResult result;
  if (control.resume) {
    ArchiveReader& a = *control.resume;
    std::int64_t step = 0;
    archive_run(a, step);
    if (root) observer.resume_output(a);
    powder.archive_state(a);
    if (control.on_resumed) control.on_resumed();
    first_step = step + 1;
    result.resumed_from_step = step;
  } else {
    report(true, true);
    ++snapshot;
  }
  auto seconds = [&] { return std::chrono::duration<double>(clock::now() - start).count(); };
  for (std::int64_t s = first_step; s <= n_steps; ++s) {
    powder.step();
    const dem::Index bad = dem::first_non_finite(powder.engine().particles());
    if (comm.any(bad < powder.engine().particles().size())) {
      report(true, true);
      throw Error(
          fmt::format("the state is not finite at step {} (t = {:.6g} s) on {} of the {} ranks; snapshot {} "
                      "holds the state. A time step too long for the contacts, or an input value far out "
                      "of range, does this",
                      s, powder.time(), comm.sum(std::int64_t{bad < powder.engine().particles().size()}),
                      comm.size(), snapshot));
    }
    max_overlap = std::max(max_overlap, powder.engine().max_overlap_evaluated());
    const bool series = s % series_every == 0 || s == n_steps, snap = s % snapshot_every == 0 || s == n_steps;
    if (series || snap) {
      report(series, snap);
      if (snap) ++snapshot;
    }
    if (root && (s % 200 == 0 || s == n_steps))
      observer.on_progress({s, n_steps, powder.time(), seconds(), 0.0, 0.0, first_step - 1});
    control.after_step(s, n_steps, powder.time(), [&](ArchiveWriter& a) {
      const double elapsed = seconds();
      wall_before += elapsed;
      std::int64_t step = s;
      archive_run(a, step);
      wall_before -= elapsed;
      if (root) observer.save_output(a);
      powder.archive_state(a);
    });
  }
  result.n_steps = n_steps;
  result.wall_seconds = comm.max(seconds() + wall_before);
  result.final_energy = powder.energy();
  result.max_overlap = comm.max(powder.engine().max_overlap());
  result.max_overlap_run = comm.max(max_overlap);
  result.n_list_builds = powder.n_redistributions();
  result.n_particles = static_cast<std::size_t>(comm.sum(static_cast<std::int64_t>(powder.n_owned())));
  result.n_contacts =
      static_cast<std::size_t>(comm.sum(static_cast<std::int64_t>(powder.engine().n_touching_contacts())));
  return result;
}

}  // namespace pdamp::scenario
