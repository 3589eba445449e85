#include "coupling/coupled_system.hpp"

#include <chrono>
#include <cmath>

#include "core/error.hpp"

namespace pdamp::coupling {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

FaceContactParams face_params(const dem::DemSystem& powder, double face_friction) {
  FaceContactParams p;
  p.law = powder.params().law;
  if (face_friction >= 0.0) p.law.friction = face_friction;
  p.dt = powder.params().dt;
  p.margin = powder.params().skin;
  p.n_threads = powder.params().n_threads;
  return p;
}

}  // namespace

CoupledSystem::CoupledSystem(dem::DemSystem& powder, fem::StructuralDynamics& structure,
                             InterfaceSurface interface, const CouplingParams& params, double face_friction)
    : powder_(powder),
      structure_(structure),
      params_(params),
      faces_(std::move(interface), face_params(powder, face_friction)) {
  PDAMP_REQUIRE(params_.tolerance > 0.0, "coupling.tolerance: {}, must be > 0", params_.tolerance);
  PDAMP_REQUIRE(params_.max_iterations >= 1, "coupling.max_iterations: {}, must be >= 1",
                params_.max_iterations);
  PDAMP_REQUIRE(params_.relaxation_factor > 0.0 && params_.relaxation_factor <= 1.0,
                "coupling.relaxation_factor: {}, must be in (0, 1]", params_.relaxation_factor);
  PDAMP_REQUIRE(params_.substeps >= 1, "coupling.substeps: {}, must be >= 1", params_.substeps);
  const double dt_powder = powder_.params().dt, dt_structure = structure_.params().dt;
  PDAMP_REQUIRE(std::abs(params_.substeps * dt_powder - dt_structure) <= 1e-12 * dt_structure,
                "coupling: the structure's time step {} is not {} x the powder's {}", dt_structure,
                params_.substeps, dt_powder);
  const std::size_t n_full = static_cast<std::size_t>(structure_.model().n_full_dofs());
  interface_force_.assign(n_full, 0.0);
  trial_force_.assign(n_full, 0.0);
  const std::size_t n_if = faces_.surface().n_nodes();
  node_position_.resize(n_if);
  node_step_.resize(n_if);

  // The initial state: contacts of the powder with the faces at rest, in both partitions.
  structure_.set_initial_state({}, {}, 0.0);
  interface_displacement(faces_.surface(), structure_.state(), d_start_);
  fixed_point_.d_ps = d_start_;
  evaluate_faces(fixed_point_.d_ps, 0.0);
  faces_.commit();
  add_face_forces(faces_, powder_);
  const dem::ContactEnergy e = faces_.committed_energy(powder_.particles());
  powder_.add_initial_energy(e.normal_spring + e.tangential_spring + e.rolling_spring + e.adhesion);
  scatter_interface_force(faces_.surface(), faces_.node_force(), 1.0, interface_force_);
  structure_.set_initial_state({}, {}, 0.0, interface_force_, interface_timing());
}

void CoupledSystem::evaluate_faces(const std::vector<double>& d_ps, double history_dt) {
  interface_motion(faces_.surface(), d_ps, d_start_, node_position_, node_step_);
  faces_.evaluate(powder_.particles(), node_position_, node_step_, history_dt, powder_.n_list_builds());
}

bool CoupledSystem::check_convergence(int k, double scale) {
  interface_displacement(faces_.surface(), structure_.trial(), fixed_point_.d_new);
  return fixed_point_.update(params_, k, scale, report_.criterion);
}

void CoupledSystem::fail_unconverged() {
  if (!params_.continue_at_max) {
    fail(
        "coupling did not converge at step {} (t = {:.9g} s): criterion {:.6g} m/s after {} iterations, "
        "epsilon {:.6g} (raise coupling.max_iterations, use relaxation, or set coupling.on_max_iterations: "
        "continue)",
        structure_.state().step + 1, structure_.state().time + structure_.params().dt, report_.criterion,
        report_.iterations, params_.tolerance);
  }
  report_.at_cap = true;
}

const CouplingStepReport& CoupledSystem::step() {
  if (params_.substeps > 1) return substepped_step();
  const double dt = powder_.params().dt;
  report_ = CouplingStepReport{};
  predict_interface(faces_.surface(), structure_.state(), params_.predictor, dt, d_start_, fixed_point_.d_ps);
  const std::size_t n = d_start_.size();

  auto t0 = Clock::now();
  std::optional<dem::DemSystem> saved;
  if (params_.full_reevaluation) saved.emplace(powder_);
  powder_.begin_step();
  statistics_.particle_seconds += seconds_since(t0);

  const double scale = 1.0 / (dt * std::sqrt(static_cast<double>(n)));
  fixed_point_.omega = params_.relaxation_factor;
  bool converged = false;
  for (int k = 1; k <= params_.max_iterations && !converged; ++k) {
    if (params_.full_reevaluation && k > 1) {
      t0 = Clock::now();
      powder_ = *saved;
      powder_.begin_step();
      statistics_.particle_seconds += seconds_since(t0);
    }
    t0 = Clock::now();
    evaluate_faces(fixed_point_.d_ps, dt);
    scatter_interface_force(faces_.surface(), faces_.node_force(), 1.0, trial_force_);
    statistics_.face_seconds += seconds_since(t0);

    t0 = Clock::now();
    const fem::StepReport& newton = structure_.solve_step(trial_force_);
    statistics_.structure_seconds += seconds_since(t0);
    report_.structural_iterations += newton.iterations;
    report_.iterations = k;
    converged = check_convergence(k, scale);
  }
  if (!converged) fail_unconverged();

  // Accept: the powder ends its step with the last face forces, the structure commits their solution.
  t0 = Clock::now();
  add_face_forces(faces_, powder_);
  powder_.finish_step();
  powder_.add_boundary_energy(faces_.dissipated(), faces_.wall_work());
  faces_.commit();
  statistics_.particle_seconds += seconds_since(t0);
  accept(faces_.wall_work());
  return report_;
}

void CoupledSystem::run_substeps(const std::vector<double>& d_ps, double* wall_work) {
  const int m = params_.substeps;
  const double dt = powder_.params().dt;
  const auto& surface = faces_.surface();
  const std::size_t n_nodes = surface.n_nodes();
  // The trapezoidal rule over the step's m powder steps, f_0 being the last evaluation of the step before
  // (the faces' state at the start of this one): the impulse velocity Verlet gives the particles.
  node_force_sum_.assign(n_nodes, Vec3{});
  add_weighted(node_force_sum_, faces_.node_force(), 0.5);
  substep_node_step(surface, d_start_, d_ps, m, node_step_);
  *wall_work = 0.0;
  for (int j = 1; j <= m; ++j) {
    auto t0 = Clock::now();
    powder_.begin_step();
    statistics_.particle_seconds += seconds_since(t0);
    t0 = Clock::now();
    substep_node_position(surface, d_start_, d_ps, j, m, node_position_);
    faces_.evaluate(powder_.particles(), node_position_, node_step_, dt, powder_.n_list_builds());
    add_weighted(node_force_sum_, faces_.node_force(), j == m ? 0.5 : 1.0);
    statistics_.face_seconds += seconds_since(t0);
    t0 = Clock::now();
    add_face_forces(faces_, powder_);
    powder_.finish_step();
    powder_.add_boundary_energy(faces_.dissipated(), faces_.wall_work());
    *wall_work += faces_.wall_work();
    faces_.commit();
    statistics_.particle_seconds += seconds_since(t0);
  }
  scatter_interface_force(surface, node_force_sum_, m, trial_force_);
}

const CouplingStepReport& CoupledSystem::substepped_step() {
  const double h = structure_.params().dt;
  report_ = CouplingStepReport{};
  predict_interface(faces_.surface(), structure_.state(), params_.predictor, h, d_start_, fixed_point_.d_ps);
  const std::size_t n = d_start_.size();
  // The start-of-step states, for retries; copy-assigned, so that their storage is reused.
  auto t0 = Clock::now();
  if (!saved_powder_) {
    saved_powder_ = std::make_unique<dem::DemSystem>(powder_);
    saved_faces_ = std::make_unique<FaceContactField>(faces_);
  } else {
    *saved_powder_ = powder_;
    *saved_faces_ = faces_;
  }
  statistics_.restore_seconds += seconds_since(t0);

  const double scale = 1.0 / (h * std::sqrt(static_cast<double>(n)));
  fixed_point_.omega = params_.relaxation_factor;
  bool converged = false;
  double wall_work = 0.0;
  for (int k = 1; k <= params_.max_iterations && !converged; ++k) {
    if (k > 1) {
      t0 = Clock::now();
      powder_ = *saved_powder_;
      faces_ = *saved_faces_;
      statistics_.restore_seconds += seconds_since(t0);
    }
    run_substeps(fixed_point_.d_ps, &wall_work);
    t0 = Clock::now();
    const fem::StepReport& newton = structure_.solve_step(trial_force_, fem::InterfaceTiming::kStepMean);
    statistics_.structure_seconds += seconds_since(t0);
    report_.structural_iterations += newton.iterations;
    report_.iterations = k;
    converged = check_convergence(k, scale);
  }
  if (!converged) fail_unconverged();
  accept(wall_work);
  return report_;
}

void CoupledSystem::accept(double step_wall_work) {
  auto t0 = Clock::now();
  structure_.commit_step();
  statistics_.structure_seconds += seconds_since(t0);

  // Interface work on the structure as the structure books it: by the trapezoidal rule for forces at the
  // step's end, as the mean force times the displacement for multi-rate steps.
  interface_energy_.work_on_structure += interface_work(faces_.surface(), structure_.state(), d_start_,
                                                        interface_force_, trial_force_, params_.substeps > 1);
  interface_energy_.work_on_particles += step_wall_work;
  interface_force_.swap(trial_force_);

  ++statistics_.n_steps;
  statistics_.n_iterations += report_.iterations;
  statistics_.max_iterations = std::max(statistics_.max_iterations, report_.iterations);
  if (report_.at_cap) ++statistics_.n_steps_at_cap;
}

dem::EnergyLedger CoupledSystem::powder_energy() const {
  dem::EnergyLedger ledger = powder_.energy();
  const dem::ContactEnergy e = faces_.committed_energy(powder_.particles());
  ledger.normal_spring += e.normal_spring;
  ledger.tangential_spring += e.tangential_spring;
  ledger.rolling_spring += e.rolling_spring;
  ledger.adhesion += e.adhesion;
  return ledger;
}

double CoupledSystem::max_overlap() const {
  return std::max(powder_.max_overlap(), faces_.max_overlap());
}

std::vector<int> CoupledSystem::contact_counts() const {
  std::vector<int> counts = powder_.contact_counts();
  const std::vector<int> face_counts = faces_.contact_counts(powder_.particles());
  for (std::size_t i = 0; i < counts.size(); ++i) counts[i] += face_counts[i];
  return counts;
}

}  // namespace pdamp::coupling
