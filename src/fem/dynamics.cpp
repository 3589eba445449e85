#include "fem/dynamics.hpp"

#include "core/error.hpp"

#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace pdamp::fem {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double norm2_of(std::span<const double> x) {
  double s = 0.0;
  for (const double v : x) s += v * v;
  return std::sqrt(s);
}

void resize_state(StructureState& s, std::int32_t n) {
  for (auto* v : {&s.displacement, &s.velocity, &s.acceleration, &s.internal_force, &s.external_force})
    v->assign(n, 0.0);
}

}  // namespace

Vec3 StructureState::node_displacement(std::int32_t node) const {
  return {displacement[3 * node], displacement[3 * node + 1], displacement[3 * node + 2]};
}
std::string StructureState::first_non_finite() const {
  for (const std::vector<double>* field : {&displacement, &velocity}) {
    const auto bad = std::find_if(field->begin(), field->end(), [](double u) { return !std::isfinite(u); });
    if (bad == field->end()) continue;
    const auto dof = static_cast<std::size_t>(bad - field->begin());
    return fmt::format("the {} of DOF {} (node {}, component {}) is {}",
                       field == &displacement ? "displacement" : "velocity", dof, dof / 3, "xyz"[dof % 3],
                       *bad);
  }
  return {};
}

Vec3 StructureState::node_velocity(std::int32_t node) const {
  return {velocity[3 * node], velocity[3 * node + 1], velocity[3 * node + 2]};
}

StructuralDynamics::StructuralDynamics(const StructuralModel& model, const DynamicsParams& params)
    : model_(model), params_(params), method_(GeneralizedAlpha::from_spectral_radius(params.rho_inf)) {
  PDAMP_REQUIRE(params.dt > 0.0 && std::isfinite(params.dt), "time.dt: {}, must be > 0", params.dt);
  const NewtonParams& nw = params.newton;
  PDAMP_REQUIRE(nw.max_iterations >= 1, "newton.max_iterations: {}, must be >= 1", nw.max_iterations);
  PDAMP_REQUIRE(nw.residual_tolerance > 0.0, "newton.residual_tolerance: {}, must be > 0",
                nw.residual_tolerance);
  PDAMP_REQUIRE(nw.increment_tolerance > 0.0, "newton.increment_tolerance: {}, must be > 0",
                nw.increment_tolerance);
  PDAMP_REQUIRE(nw.residual_floor >= 0.0 && nw.increment_floor >= 0.0, "newton: floors must be >= 0");
  const std::int32_t n = model.n_full_dofs();
  const std::int32_t n_free = model.n_free_dofs();
  resize_state(committed_, n);
  resize_state(trial_, n);
  for (auto* v : {&weighted_external_, &weighted_acceleration_, &inertia_, &damping_force_, &velocity_mix_})
    v->assign(n, 0.0);
  for (auto* v : {&residual_free_, &increment_free_, &scratch_free_, &scratch2_free_}) v->assign(n_free, 0.0);
  keff_values_.assign(model.pattern().n_nonzeros(), 0.0);
  if (model.params().rayleigh.stiffness != 0.0) {
    k0_values_.assign(model.pattern().n_nonzeros(), 0.0);
    const std::vector<double> zero(n, 0.0);
    model.add_tangent(zero, 1.0, k0_values_);
  }
  factor_ = std::make_unique<SparseCholesky>(model.pattern(), params.cholesky);
  set_initial_state({}, {}, 0.0);
}

StructuralDynamics::~StructuralDynamics() = default;

void StructuralDynamics::evaluate_internal_force(std::span<const double> d, std::span<double> f,
                                                 double* energy) {
  const auto start = Clock::now();
  model_.internal_force(d, f, energy, workspace_);
  statistics_.internal_force_seconds += seconds_since(start);
  ++statistics_.n_force_evaluations;
}

void StructuralDynamics::damping_force(std::span<const double> v, std::span<double> f) {
  const RayleighDamping& c = model_.params().rayleigh;
  std::fill(f.begin(), f.end(), 0.0);
  if (!c.enabled()) return;
  if (c.mass != 0.0) {
    model_.apply_mass(v, f);
    for (double& x : f) x *= c.mass;
  }
  if (c.stiffness != 0.0) {
    model_.gather_free(v, scratch_free_);
    symmetric_multiply(model_.pattern(), k0_values_.data(), scratch_free_.data(), scratch2_free_.data());
    const auto free_to_full = model_.free_to_full();
    for (std::size_t q = 0; q < free_to_full.size(); ++q)
      f[free_to_full[q]] += c.stiffness * scratch2_free_[q];
  }
}

void StructuralDynamics::set_initial_state(std::span<const double> d, std::span<const double> v, double t,
                                           std::span<const double> interface_force, InterfaceTiming timing) {
  const std::int32_t n = model_.n_full_dofs();
  for (auto span : {d, v, interface_force})
    PDAMP_REQUIRE(span.empty() || static_cast<std::int32_t>(span.size()) == n,
                  "structure: initial field of size {}, expected {} (3 per node)", span.size(), n);
  StructureState& s = committed_;
  resize_state(s, n);
  s.step = 0;
  s.time = t;
  start_time_ = t;
  const auto full_to_free = model_.full_to_free();
  for (std::int32_t k = 0; k < n; ++k) {
    if (full_to_free[k] < 0) continue;  // Dirichlet DOFs stay zero
    if (!d.empty()) s.displacement[k] = d[k];
    if (!v.empty()) s.velocity[k] = v[k];
  }
  evaluate_internal_force(s.displacement, s.internal_force, &s.strain_energy);
  model_.external_force(t, s.external_force);
  const bool carried = timing == InterfaceTiming::kAtStepEnd;
  if (!interface_force.empty() && carried)
    for (std::int32_t k = 0; k < n; ++k) s.external_force[k] += interface_force[k];
  damping_force(s.velocity, damping_force_);
  // M a0 = F_ext - F_int - C v0 on the free DOFs.
  std::vector<double> rhs(model_.n_free_dofs());
  const auto free_to_full = model_.free_to_full();
  double rhs_norm = 0.0;
  for (std::size_t q = 0; q < free_to_full.size(); ++q) {
    const std::int32_t k = free_to_full[q];
    rhs[q] = s.external_force[k] - s.internal_force[k] - damping_force_[k] +
             (!interface_force.empty() && !carried ? interface_force[k] : 0.0);
    rhs_norm = std::max(rhs_norm, std::abs(rhs[q]));
  }
  std::fill(s.acceleration.begin(), s.acceleration.end(), 0.0);
  if (rhs_norm > 0.0) {
    CholeskyOptions exact = params_.cholesky;  // a_0 enters every later step: solve it in double
    exact.mixed_precision_solve = false;
    SparseCholesky mass_factor(model_.pattern(), exact);
    mass_factor.factorize(model_.mass_values().data());
    mass_factor.solve(rhs.data(), rhs.data());
    model_.scatter_free(rhs, s.acceleration);
  }
  std::vector<double> mv(n);
  model_.apply_mass(s.velocity, mv);
  double ke = 0.0;
  for (std::int32_t k = 0; k < n; ++k) ke += s.velocity[k] * mv[k];
  s.kinetic_energy = 0.5 * ke;
  s.external_work = 0.0;
  has_trial_ = false;
}

void StructuralDynamics::refactor(std::span<const double> d) {
  auto start = Clock::now();
  const double dt = params_.dt;
  const double c_m = method_.mass_coefficient(dt);
  const auto& mass = model_.mass_values();
  const RayleighDamping& c = model_.params().rayleigh;
  const double c_c = method_.damping_coefficient(dt);
  for (std::size_t p = 0; p < keff_values_.size(); ++p) keff_values_[p] = (c_m + c_c * c.mass) * mass[p];
  if (c.stiffness != 0.0)
    for (std::size_t p = 0; p < keff_values_.size(); ++p)
      keff_values_[p] += c_c * c.stiffness * k0_values_[p];
  model_.add_tangent(d, method_.stiffness_coefficient(), keff_values_);
  statistics_.tangent_seconds += seconds_since(start);
  start = Clock::now();
  factor_->factorize(keff_values_.data());
  statistics_.factorize_seconds += seconds_since(start);
  ++statistics_.n_factorizations;
  ++report_.factorizations;
  factor_valid_ = true;
  factor_displacement_.assign(d.begin(), d.end());
}

double StructuralDynamics::residual(const StructureState& start, StructureState& next, double* f_ref) {
  const double dt = params_.dt;
  const GeneralizedAlpha& m = method_;
  const auto free_to_full = model_.free_to_full();
  for (const std::int32_t k : free_to_full) {
    next.acceleration[k] = m.acceleration(next.displacement[k], start.displacement[k], start.velocity[k],
                                          start.acceleration[k], dt);
    next.velocity[k] = m.velocity(start.velocity[k], start.acceleration[k], next.acceleration[k], dt);
    weighted_acceleration_[k] = m.weighted_acceleration(start.acceleration[k], next.acceleration[k]);
  }
  evaluate_internal_force(next.displacement, next.internal_force, &next.strain_energy);
  model_.apply_mass(weighted_acceleration_, inertia_);
  const bool damped = model_.params().rayleigh.enabled();
  if (damped) {
    for (const std::int32_t k : free_to_full)
      velocity_mix_[k] = m.weighted_force(start.velocity[k], next.velocity[k]);
    damping_force(velocity_mix_, damping_force_);
  }
  double r2 = 0.0, ext2 = 0.0, inertia2 = 0.0, int2 = 0.0;
  for (std::size_t q = 0; q < free_to_full.size(); ++q) {
    const std::int32_t k = free_to_full[q];
    const double f_ext = m.weighted_force(start.external_force[k], next.external_force[k]) +
                         (mean_force_.empty() ? 0.0 : mean_force_[k]);
    const double f_int = m.weighted_force(start.internal_force[k], next.internal_force[k]);
    const double r = f_ext - inertia_[k] - f_int - (damped ? damping_force_[k] : 0.0);
    residual_free_[q] = r;
    r2 += r * r, ext2 += f_ext * f_ext, inertia2 += inertia_[k] * inertia_[k], int2 += f_int * f_int;
  }
  *f_ref = std::sqrt(std::max({ext2, inertia2, int2}));
  return std::sqrt(r2);
}

const StepReport& StructuralDynamics::solve_step(std::span<const double> interface_force,
                                                 InterfaceTiming timing) {
  const auto step_start = Clock::now();
  const std::int32_t n = model_.n_full_dofs();
  PDAMP_REQUIRE(interface_force.empty() || static_cast<std::int32_t>(interface_force.size()) == n,
                "structure: interface force of size {}, expected {} (3 per node)", interface_force.size(), n);
  const NewtonParams& nw = params_.newton;
  const double dt = params_.dt;
  const StructureState& s = committed_;
  StructureState& next = trial_;
  has_trial_ = false;
  report_ = StepReport{};
  next.step = s.step + 1;
  // Time from the step count, so that long runs do not accumulate round-off in t.
  next.time = start_time_ + static_cast<double>(next.step) * dt;
  model_.external_force(next.time, next.external_force);
  mean_force_.clear();
  if (timing == InterfaceTiming::kStepMean)
    mean_force_.assign(interface_force.begin(), interface_force.end());
  else if (!interface_force.empty())
    for (std::int32_t k = 0; k < n; ++k) next.external_force[k] += interface_force[k];

  const auto free_to_full = model_.free_to_full();
  std::fill(next.displacement.begin(), next.displacement.end(), 0.0);
  for (const std::int32_t k : free_to_full) {
    next.displacement[k] = nw.predictor == Predictor::kTaylor
                               ? s.displacement[k] + dt * s.velocity[k] + 0.5 * dt * dt * s.acceleration[k]
                               : s.displacement[k];
  }
  double f_ref = 0.0;
  double r_norm = residual(s, next, &f_ref);
  const auto relative = [&](double r) { return f_ref > 0.0 ? r / f_ref : r; };
  report_.relative_residuals.push_back(relative(r_norm));
  bool converged = r_norm <= nw.residual_floor;  // nothing moves: the predictor is the solution
  bool need_factor = !factor_valid_ || !nw.reuse_factor;
  int k = 0;
  while (!converged && k < nw.max_iterations) {
    ++k;
    if (need_factor) {
      // A step's first tangent at the start-of-step state (a valid, converged configuration; the
      // predictor may be far off after a sudden load); later ones at the current iterate.
      try {
        refactor(k == 1 ? std::span<const double>(s.displacement)
                        : std::span<const double>(next.displacement));
      } catch (const Error& e) {
        factor_valid_ = false;
        statistics_.step_seconds += seconds_since(step_start);
        fail("structure: step {} (t = {:.9g} s), Newton iteration {}: {}", next.step, next.time, k, e.what());
      }
    }
    const auto solve_start = Clock::now();
    factor_->solve(residual_free_.data(), increment_free_.data());
    statistics_.solve_seconds += seconds_since(solve_start);
    for (std::size_t q = 0; q < free_to_full.size(); ++q)
      next.displacement[free_to_full[q]] += increment_free_[q];
    const double previous = r_norm;
    r_norm = residual(s, next, &f_ref);
    const double delta = norm2_of(increment_free_);
    report_.relative_residuals.push_back(relative(r_norm));
    report_.increments.push_back(delta);
    if (!std::isfinite(r_norm)) break;
    const double theta = previous > 0.0 ? r_norm / previous : 0.0;
    const double error_estimate = std::min(
        delta, theta < 1.0 ? delta * theta / (1.0 - theta) : std::numeric_limits<double>::infinity());
    const bool residual_ok = r_norm <= std::max(nw.residual_tolerance * f_ref, nw.residual_floor);
    const bool increment_ok =
        error_estimate <= std::max(nw.increment_tolerance * norm2_of(next.displacement), nw.increment_floor);
    converged = residual_ok && increment_ok;
    need_factor = !nw.reuse_factor || theta > nw.refactor_contraction || k >= nw.refactor_iterations;
  }
  report_.iterations = k;
  statistics_.n_iterations += k;
  if (!converged) {
    factor_valid_ = false;  // the next attempt starts with a fresh tangent
    statistics_.step_seconds += seconds_since(step_start);
    fail(
        "structure: Newton did not converge in step {} (t = {:.9g} s) after {} iterations; relative "
        "residuals ||r_k||/f_ref (f_ref = {:.3e} N): [{:.3e}]; increments ||delta_k|| [m]: [{:.3e}]",
        next.step, next.time, k, f_ref, fmt::join(report_.relative_residuals, ", "),
        fmt::join(report_.increments, ", "));
  }
  // Energies of the trial state.
  model_.apply_mass(next.velocity, inertia_);
  double ke = 0.0, work = 0.0;
  for (std::int32_t j = 0; j < n; ++j) {
    ke += next.velocity[j] * inertia_[j];
    work += (0.5 * (s.external_force[j] + next.external_force[j]) +
             (mean_force_.empty() ? 0.0 : mean_force_[j])) *
            (next.displacement[j] - s.displacement[j]);
  }
  next.kinetic_energy = 0.5 * ke;
  next.external_work = s.external_work + work;
  has_trial_ = true;
  statistics_.step_seconds += seconds_since(step_start);
  return report_;
}

void StructuralDynamics::commit_step() {
  PDAMP_REQUIRE(has_trial_, "structure: commit_step without a solved step");
  std::swap(committed_, trial_);
  has_trial_ = false;
  ++statistics_.n_steps;
}

const StepReport& StructuralDynamics::advance(std::span<const double> interface_force) {
  solve_step(interface_force);
  commit_step();
  return report_;
}

}  // namespace pdamp::fem
