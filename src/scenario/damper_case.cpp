#include "scenario/damper_case.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <vector>

#include "core/error.hpp"
#include "fem/modes.hpp"
#include "scenario/dem_case.hpp"

namespace pdamp::scenario {

namespace {

/// A damper run loop's own state in a checkpoint: the header, the snapshot count, the wall time of the
/// segments before, the monitor's history.
template <class Archive>
void archive_damper_loop(Archive& a, std::int64_t n_steps, std::int64_t& step, int& snapshot,
                         double& wall_before, DamperRunResult& result) {
  archive_run_header(a, RunKind::kDamper, n_steps, step);
  a("run.snapshot", snapshot);
  a("run.wall_before", wall_before), a("run.time", result.time);
  a("run.monitor_displacement", result.monitor_displacement);
}

/// The steps between two checks of the decay stop: one period of the empty structure's lowest mode.
std::int64_t decay_check_every(const DecayStop& stop, double first_mode_hz, double dt) {
  if (!stop.enabled || !(first_mode_hz > 0.0)) return 0;
  return std::max<std::int64_t>(1, std::llround(1.0 / (first_mode_hz * dt)));
}

}  // namespace

DamperRunResult run_damper_case(const DamperCase& damper, DamperObserver& observer,
                                const RunControl& control) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const fem::StructuralModel model(damper.mesh, damper.structure);
  fem::StructuralDynamics structure(model, damper.dynamics);
  dem::ParticleStore store;
  store.reserve(damper.particles.size());
  for (const dem::ParticleInit& p : damper.particles) store.add(p, damper.powder.density);
  dem::DemSystem powder(damper.powder, std::move(store), {});
  coupling::CoupledSystem system(
      powder, structure, coupling::make_interface(model.mesh(), model.mesh().face_set(damper.interface_set)),
      damper.coupling, damper.face_friction);
  const std::int32_t monitor = model.mesh().single_node(damper.monitor);
  const SystemView view(system, model, monitor);

  DamperRunResult result;
  result.n_particles = damper.particles.size();
  result.n_free_dofs = model.n_free_dofs();
  result.n_interface_dofs = system.faces().surface().n_dofs();
  result.structure_mass = model.total_mass();
  result.first_mode_hz = fem::first_natural_frequency(model);
  observer.on_first_mode(result.first_mode_hz);
  result.initial_max_overlap = system.max_overlap();
  const double dt = damper.dynamics.dt;
  const std::int64_t n_steps = step_count(damper.duration, dt);
  const std::int64_t series_every = output_every(damper.series_interval, dt, n_steps);
  const std::int64_t snapshot_every = output_every(damper.snapshot_interval, dt, n_steps);
  auto record = [&]() {
    const fem::StructureState& s = structure.state();
    result.time.push_back(s.time);
    result.monitor_displacement.push_back(s.node_displacement(monitor));
  };
  result.time.reserve(n_steps + 1);
  result.monitor_displacement.reserve(n_steps + 1);
  int snapshot = 0;
  std::int64_t first_step = 1;
  double wall_before = 0.0;  // run time of the segments before a resume
  // The loop's state and the engines', in one archive (checkpoints); a resume reads it in the same order.
  auto archive_run = [&](auto& a, std::int64_t& step) {
    archive_damper_loop(a, n_steps, step, snapshot, wall_before, result);
  };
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
    record();
    observer.on_step(view);
    observer.on_series(view);
    observer.on_snapshot(view, snapshot++);
  }
  result.setup_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  const auto t_run = Clock::now();
  Clock::duration in_output{};
  auto last_snapshot = [&] {
    observer.on_series(view);
    observer.on_snapshot(view, snapshot);
    return snapshot++;
  };
  const std::int64_t check_every = decay_check_every(damper.stop, result.first_mode_hz, dt);
  std::int64_t steps_taken = first_step - 1;
  for (std::int64_t k = first_step; k <= n_steps; ++k) {
    system.step();
    // A state that is no longer finite stops the run within its step (docs/reliability.md).
    stop_if_not_finite(powder.particles(), k, structure.state().time, last_snapshot);
    if (const std::string bad = structure.state().first_non_finite(); !bad.empty()) {
      const int shot = last_snapshot();
      throw Error(
          fmt::format("the state is not finite at step {} (t = {:.6g} s): the structure's {}; snapshot {} "
                      "holds the state",
                      k, structure.state().time, bad.substr(4), shot));
    }
    record();
    // The decay stop (DamperCase::stop): decided from the recorded history alone, so that a resumed run
    // stops at the same step.
    const bool last =
        k == n_steps || (check_every > 0 && k % check_every == 0 &&
                         decay_has_died(damper.stop, result.time, result.monitor_displacement,
                                        static_cast<std::size_t>(check_every), &result.stop_reason));
    const auto t_output = Clock::now();
    observer.on_step(view);
    if (k % series_every == 0 || last) observer.on_series(view);
    if (k % snapshot_every == 0 || last) observer.on_snapshot(view, snapshot++);
    if (k % 20 == 0 || last) {
      observer.on_progress({k, n_steps, structure.state().time,
                            std::chrono::duration<double>(Clock::now() - t_run).count(), 0.0, 0.0,
                            first_step - 1});
    }
    // The last step writes no checkpoint (as after_step's last step of n_steps).
    control.after_step(k, last ? k : n_steps, structure.state().time, [&](ArchiveWriter& a) {
      // The checkpoint's wall time is that of every segment so far.
      const double elapsed = std::chrono::duration<double>(Clock::now() - t_run).count();
      wall_before += elapsed;
      std::int64_t step = k;
      archive_run(a, step);
      wall_before -= elapsed;
      observer.save_output(a);
      system.archive_state(a);
    });
    in_output += Clock::now() - t_output;
    steps_taken = k;
    if (last) break;
  }
  result.output_seconds = std::chrono::duration<double>(in_output).count();
  result.n_steps = steps_taken;
  result.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count() + wall_before;
  result.coupling = system.statistics();
  result.structure = structure.statistics();
  result.powder_energy = system.powder_energy();
  result.interface_energy = system.interface_energy();
  result.max_overlap = system.max_overlap();
  return result;
}

namespace {

/// The coupled damper on several ranks as its observer sees it. Built on every rank at once for the series
/// (the powder's ledger and the interface work, reduced) and the snapshots (this rank's piece, with its whole
/// contact counts); for the steps' rows, on rank 0 alone (nothing reduced).
class RankDamperView final : public DamperView {
 public:
  enum class Parts { kStep, kSeries, kSnapshot };
  RankDamperView(const coupling::DistributedCoupledSystem& system, const fem::Mesh& mesh,
                 std::int32_t monitor, Parts parts)
      : system_(system), mesh_(mesh), monitor_(monitor) {
    if (parts == Parts::kSeries) {
      energy_ = system.powder_energy();
      interface_ = system.interface_energy();
    } else if (parts == Parts::kSnapshot) {
      particles_ = system.powder().owned_particles();
      counts_ = system.owned_contact_counts();
    }
  }
  double time() const override { return system_.time(); }
  std::int64_t step() const override { return system_.step_count(); }
  const fem::StructureState& structure_state() const override {
    return system_.structure() ? system_.structure()->state() : no_structure_;
  }
  const fem::Mesh& mesh() const override { return mesh_; }
  std::int32_t monitor_node() const override { return monitor_; }
  const coupling::CouplingStepReport& report() const override { return system_.report(); }
  dem::EnergyLedger powder_energy() const override { return energy_; }
  coupling::InterfaceEnergy interface_energy() const override { return interface_; }
  const dem::ParticleStore& particles() const override { return particles_; }
  std::vector<int> contact_counts() const override { return counts_; }

 private:
  const coupling::DistributedCoupledSystem& system_;
  const fem::Mesh& mesh_;
  std::int32_t monitor_;
  dem::EnergyLedger energy_;
  coupling::InterfaceEnergy interface_;
  dem::ParticleStore particles_;
  std::vector<int> counts_;
  fem::StructureState no_structure_;
};

}  // namespace

DamperRunResult run_damper_case_on_ranks(const Communicator& comm, const DamperCase& damper,
                                         DamperObserver& observer, const RunControl& control) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const bool root = comm.rank() == 0;
  dem::ParticleStore share;
  for (std::size_t k = 0; k < damper.particles.size(); ++k) {
    if (static_cast<int>(k % static_cast<std::size_t>(comm.size())) == comm.rank())
      share.add(damper.particles[k], damper.powder.density);
  }
  dem::DistributedDem powder(comm, damper.powder, share, {});
  // The structure on rank 0 alone; every rank holds the mesh for the interface.
  std::optional<fem::StructuralModel> model;
  std::optional<fem::StructuralDynamics> structure;
  if (root) {
    model.emplace(damper.mesh, damper.structure);
    structure.emplace(*model, damper.dynamics);
  }
  coupling::DistributedCoupledSystem system(
      comm, powder, root ? &*structure : nullptr,
      coupling::make_interface(damper.mesh, damper.mesh.face_set(damper.interface_set)), damper.coupling,
      damper.face_friction);
  const std::int32_t monitor = damper.mesh.single_node(damper.monitor);
  using Parts = RankDamperView::Parts;

  DamperRunResult result;
  result.n_ranks = comm.size();
  result.n_particles = damper.particles.size();
  result.n_interface_dofs = system.faces().surface().n_dofs();
  if (root) {
    result.n_free_dofs = model->n_free_dofs();
    result.structure_mass = model->total_mass();
    result.first_mode_hz = fem::first_natural_frequency(*model);
    observer.on_first_mode(result.first_mode_hz);
  }
  result.initial_max_overlap = system.max_overlap();
  const double dt = damper.dynamics.dt;
  const std::int64_t n_steps = step_count(damper.duration, dt);
  const std::int64_t series_every = output_every(damper.series_interval, dt, n_steps);
  const std::int64_t snapshot_every = output_every(damper.snapshot_interval, dt, n_steps);
  int snapshot = 0;
  // The steps' rows on rank 0; the series and the snapshots are collective.
  auto on_step = [&] {
    if (!root) return;
    const fem::StructureState& s = structure->state();
    result.time.push_back(s.time);
    result.monitor_displacement.push_back(s.node_displacement(monitor));
    observer.on_step(RankDamperView(system, damper.mesh, monitor, Parts::kStep));
  };
  auto report = [&](bool series, bool snap) {
    if (series) {
      const RankDamperView view(system, damper.mesh, monitor, Parts::kSeries);
      if (root) observer.on_series(view);
    }
    if (snap)
      observer.on_snapshot(RankDamperView(system, damper.mesh, monitor, Parts::kSnapshot), snapshot++);
  };
  std::int64_t first_step = 1;
  double wall_before = 0.0;  // run time of the segments before a resume
  // Each rank's checkpoint: the loop's state, rank 0's output and monitor history, this rank's system.
  auto archive_run = [&](auto& a, std::int64_t& step) {
    archive_damper_loop(a, n_steps, step, snapshot, wall_before, result);
  };
  if (control.resume) {
    ArchiveReader& a = *control.resume;
    std::int64_t step = 0;
    archive_run(a, step);
    if (root) observer.resume_output(a);
    system.archive_state(a);
    if (control.on_resumed) control.on_resumed();
    first_step = step + 1;
    result.resumed_from_step = step;
  } else {
    on_step();
    report(true, true);
  }
  result.setup_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  const auto t_run = Clock::now();
  Clock::duration in_output{};
  // Rank 0 alone knows the structure's lowest mode; every rank needs the check's interval.
  const std::int64_t check_every =
      decay_check_every(damper.stop, comm.max(root ? result.first_mode_hz : 0.0), dt);
  std::int64_t steps_taken = first_step - 1;
  for (std::int64_t k = first_step; k <= n_steps; ++k) {
    system.step();
    // A state that is no longer finite stops the run within its step on every rank.
    const bool bad_powder =
        dem::first_non_finite(powder.engine().particles()) < powder.engine().particles().size();
    const std::string bad_structure = root ? structure->state().first_non_finite() : std::string();
    if (comm.any(bad_powder || !bad_structure.empty())) {
      const int shot = snapshot;
      report(true, true);
      throw Error(fmt::format(
          "the state is not finite at step {} (t = {:.6g} s): {}; snapshot {} holds the state", k,
          system.time(),
          bad_structure.empty() ? std::string("a particle's position, velocity or angular velocity")
                                : "the structure's " + bad_structure.substr(4),
          shot));
    }
    const auto t_output = Clock::now();
    on_step();
    // The decay stop: rank 0 decides from its history, every rank learns it.
    const bool died =
        check_every > 0 && k % check_every == 0 &&
        comm.any(root && decay_has_died(damper.stop, result.time, result.monitor_displacement,
                                        static_cast<std::size_t>(check_every), &result.stop_reason));
    const bool last = k == n_steps || died;
    report(k % series_every == 0 || last, k % snapshot_every == 0 || last);
    if (root && (k % 20 == 0 || last)) {
      observer.on_progress({k, n_steps, system.time(),
                            std::chrono::duration<double>(Clock::now() - t_run).count(), 0.0, 0.0,
                            first_step - 1});
    }
    control.after_step(k, last ? k : n_steps, system.time(), [&](ArchiveWriter& a) {
      const double elapsed = std::chrono::duration<double>(Clock::now() - t_run).count();
      wall_before += elapsed;
      std::int64_t step = k;
      archive_run(a, step);
      wall_before -= elapsed;
      if (root) observer.save_output(a);
      system.archive_state(a);
    });
    in_output += Clock::now() - t_output;
    steps_taken = k;
    if (last) break;
  }
  result.output_seconds = std::chrono::duration<double>(in_output).count();
  result.n_steps = steps_taken;
  result.wall_seconds = comm.max(std::chrono::duration<double>(Clock::now() - t0).count() + wall_before);
  result.coupling = system.statistics();
  if (root) result.structure = structure->statistics();
  const coupling::InterfaceReductionStatistics& r = system.reduction_statistics();
  result.reduction = {r.n_reductions, comm.sum(r.n_sparse), comm.sum(r.bytes_sent), comm.sum(r.bytes_dense),
                      comm.sum(r.nodes_loaded)};
  result.powder_energy = system.powder_energy();
  result.interface_energy = system.interface_energy();
  result.max_overlap = system.max_overlap();
  return result;
}

}  // namespace pdamp::scenario
