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
  const double dt_powder = powder_.params().dt, dt_structure = structure_.params().dt;
  PDAMP_REQUIRE(std::abs(dt_powder - dt_structure) <= 1e-12 * dt_structure,
                "coupling: the powder's time step {} differs from the structure's {}", dt_powder,
                dt_structure);
  const std::size_t n_full = static_cast<std::size_t>(structure_.model().n_full_dofs());
  interface_force_.assign(n_full, 0.0);
  trial_force_.assign(n_full, 0.0);
  const std::size_t n_if = faces_.surface().n_nodes();
  node_position_.resize(n_if);
  node_step_.resize(n_if);

  // The initial state: contacts of the powder with the faces at rest, in both partitions.
  structure_.set_initial_state({}, {}, 0.0);
  interface_displacement(structure_.state(), d_start_);
  d_ps_ = d_start_;
  evaluate_faces(d_ps_, 0.0);
  faces_.commit();
  add_face_forces();
  const dem::ContactEnergy e = faces_.committed_energy(powder_.particles());
  powder_.add_initial_energy(e.normal_spring + e.tangential_spring + e.rolling_spring + e.adhesion);
  assemble_interface_force(interface_force_);
  structure_.set_initial_state({}, {}, 0.0, interface_force_);
}

void CoupledSystem::interface_displacement(const fem::StructureState& state, std::vector<double>& d) const {
  const auto& nodes = faces_.surface().nodes;
  d.resize(3 * nodes.size());
  for (std::size_t k = 0; k < nodes.size(); ++k)
    for (int c = 0; c < 3; ++c) d[3 * k + c] = state.displacement[3 * nodes[k] + c];
}

void CoupledSystem::evaluate_faces(const std::vector<double>& d_ps, double history_dt) {
  const auto& surface = faces_.surface();
  for (std::size_t k = 0; k < surface.n_nodes(); ++k) {
    const Vec3 d{d_ps[3 * k], d_ps[3 * k + 1], d_ps[3 * k + 2]};
    const Vec3 d0{d_start_[3 * k], d_start_[3 * k + 1], d_start_[3 * k + 2]};
    node_position_[k] = surface.reference[k] + d;
    node_step_[k] = d - d0;
  }
  faces_.evaluate(powder_.particles(), node_position_, node_step_, history_dt, powder_.n_list_builds());
}

void CoupledSystem::add_face_forces() {
  const auto& f = faces_.particle_force();
  const auto& t = faces_.particle_torque();
  for (const dem::Index i : faces_.near_wall_particles()) powder_.add_force(i, f[i], t[i]);
}

void CoupledSystem::assemble_interface_force(std::vector<double>& f) const {
  std::fill(f.begin(), f.end(), 0.0);
  const auto& nodes = faces_.surface().nodes;
  const auto& node_force = faces_.node_force();
  for (std::size_t k = 0; k < nodes.size(); ++k)
    for (int c = 0; c < 3; ++c) f[3 * nodes[k] + c] = node_force[k][c];
}

const CouplingStepReport& CoupledSystem::step() {
  const double dt = powder_.params().dt;
  report_ = CouplingStepReport{};
  const fem::StructureState& start = structure_.state();
  interface_displacement(start, d_start_);
  const std::size_t n = d_start_.size();
  // Predictor.
  d_ps_ = d_start_;
  if (params_.predictor == InterfacePredictor::kTaylor) {
    const auto& nodes = faces_.surface().nodes;
    for (std::size_t k = 0; k < nodes.size(); ++k)
      for (int c = 0; c < 3; ++c) {
        const std::size_t dof = 3 * static_cast<std::size_t>(nodes[k]) + c;
        d_ps_[3 * k + c] += dt * start.velocity[dof] + 0.5 * dt * dt * start.acceleration[dof];
      }
  }

  auto t0 = Clock::now();
  std::optional<dem::DemSystem> saved;
  if (params_.full_reevaluation) saved.emplace(powder_);
  powder_.begin_step();
  statistics_.particle_seconds += seconds_since(t0);

  const double scale = 1.0 / (dt * std::sqrt(static_cast<double>(n)));
  double omega = params_.relaxation_factor;
  bool converged = false;
  for (int k = 1; k <= params_.max_iterations; ++k) {
    if (params_.full_reevaluation && k > 1) {
      t0 = Clock::now();
      powder_ = *saved;
      powder_.begin_step();
      statistics_.particle_seconds += seconds_since(t0);
    }
    t0 = Clock::now();
    evaluate_faces(d_ps_, dt);
    assemble_interface_force(trial_force_);
    statistics_.face_seconds += seconds_since(t0);

    t0 = Clock::now();
    const fem::StepReport& newton = structure_.solve_step(trial_force_);
    statistics_.structure_seconds += seconds_since(t0);
    report_.structural_iterations += newton.iterations;
    report_.iterations = k;
    interface_displacement(structure_.trial(), d_new_);
    residual_.resize(n);
    double r2 = 0.0;
    for (std::size_t q = 0; q < n; ++q) {
      residual_[q] = d_new_[q] - d_ps_[q];
      r2 += residual_[q] * residual_[q];
    }
    report_.criterion = std::sqrt(r2) * scale;
    if (report_.criterion < params_.tolerance) {
      converged = true;
      break;
    }
    if (k == params_.max_iterations) break;
    // Relaxation of the interface displacements.
    if (params_.relaxation == Relaxation::kNone) {
      omega = 1.0;
    } else if (params_.relaxation == Relaxation::kAitken && k > 1) {
      // omega_k = -omega_{k-1} r_{k-1}.(r_k - r_{k-1}) / |r_k - r_{k-1}|^2 (Irons-Tuck, as in Kuettler &
      // Wall).
      double num = 0.0, den = 0.0;
      for (std::size_t q = 0; q < n; ++q) {
        const double dr = residual_[q] - residual_before_[q];
        num += residual_before_[q] * dr;
        den += dr * dr;
      }
      if (den > 0.0) omega = -omega * num / den;
    }
    for (std::size_t q = 0; q < n; ++q) d_ps_[q] += omega * residual_[q];
    residual_before_ = residual_;
  }
  if (!converged) {
    if (!params_.continue_at_max) {
      fail(
          "coupling did not converge at step {} (t = {:.9g} s): criterion {:.6g} m/s after {} iterations, "
          "epsilon {:.6g} (raise coupling.max_iterations, use relaxation, or set coupling.on_max_iterations: "
          "continue)",
          powder_.step_count(), powder_.time(), report_.criterion, report_.iterations, params_.tolerance);
    }
    report_.at_cap = true;
  }

  // Accept: the powder ends its step with the last face forces, the structure commits their solution.
  t0 = Clock::now();
  add_face_forces();
  powder_.finish_step();
  powder_.add_boundary_energy(faces_.dissipated(), faces_.wall_work());
  faces_.commit();
  statistics_.particle_seconds += seconds_since(t0);
  t0 = Clock::now();
  structure_.commit_step();
  statistics_.structure_seconds += seconds_since(t0);

  // Interface work on the structure by the trapezoidal rule, as the structure books external work.
  const auto& nodes = faces_.surface().nodes;
  const fem::StructureState& now = structure_.state();
  double work = 0.0;
  for (std::size_t k = 0; k < nodes.size(); ++k)
    for (int c = 0; c < 3; ++c) {
      const std::size_t dof = 3 * static_cast<std::size_t>(nodes[k]) + c;
      work +=
          0.5 * (interface_force_[dof] + trial_force_[dof]) * (now.displacement[dof] - d_start_[3 * k + c]);
    }
  interface_energy_.work_on_structure += work;
  interface_energy_.work_on_particles += faces_.wall_work();
  interface_force_.swap(trial_force_);

  ++statistics_.n_steps;
  statistics_.n_iterations += report_.iterations;
  statistics_.max_iterations = std::max(statistics_.max_iterations, report_.iterations);
  if (report_.at_cap) ++statistics_.n_steps_at_cap;
  return report_;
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
