// Structural dynamics: free vibration against the modes solver, factor reuse against full Newton,
// Newton failure report, energy balance, the coupling step API and the runner.
#include "fem/dynamics.hpp"
#include "fem/modes.hpp"
#include "fem/runner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

namespace pdamp::fem {
namespace {

/// The paper's beam with 2 mm walls so that h = 2 mm fits: 20 x 20 x 132 mm, cavity 16 x 16 x 110 mm
/// from (2, 2, 2) mm; 3,080 hex8.
BoxMeshParams coarse_beam() {
  return BoxMeshParams{{0.020, 0.020, 0.132}, {{{0.002, 0.002, 0.002}, {0.016, 0.016, 0.110}}}, 0.002};
}

/// A small hollow cantilever (8 x 8 x 40 mm, 2 mm walls, 260 hex8) for the solver-logic tests.
BoxMeshParams small_beam() {
  return BoxMeshParams{{0.008, 0.008, 0.040}, {{{0.002, 0.002, 0.002}, {0.004, 0.004, 0.030}}}, 0.002};
}

StructureParams side_load(double pressure, TimeCurve curve) {
  StructureParams p = paper_beam_params();
  p.surface_loads[0].pressure = pressure;
  p.surface_loads[0].curve = std::move(curve);
  return p;
}

TEST(FreeVibration, FrequencyFromMonitorMatchesModesSolver) {
  const Mesh mesh = make_box_mesh(coarse_beam());
  // Initial state: the static deflection under the paper's side load, then released.
  const StructuralModel loaded(mesh, side_load(1.0e5, TimeCurve::constant(1.0)));
  std::vector<double> f(loaded.n_full_dofs());
  loaded.external_force(0.0, f);
  const std::vector<double> d0 = linear_static_displacement(loaded, f);

  StructureParams free_params = paper_beam_params();
  free_params.surface_loads.clear();
  const StructuralModel model(mesh, free_params);
  ModesParams modes_params;
  modes_params.n_modes = 3;
  const ModesResult modes = natural_frequencies(model, modes_params);
  const double f1 = modes.frequencies_hz[0];
  // Bending about x and about y: equal by symmetry of the square section.
  EXPECT_NEAR(modes.frequencies_hz[1], f1, 1e-6 * f1);
  EXPECT_GT(modes.frequencies_hz[2], 2.0 * f1);

  DynamicsParams params;
  params.dt = 5e-6;
  params.rho_inf = 0.8;
  StructuralDynamics dynamics(model, params);
  dynamics.set_initial_state(d0, {});
  const std::int32_t monitor = mesh.single_node("monitor");
  const int n_steps = static_cast<int>(4.6 / f1 / params.dt);
  std::vector<double> crossings;  // times of zero crossings of u_x (about the equilibrium u = 0)
  double previous = dynamics.state().node_displacement(monitor).x;
  for (int n = 0; n < n_steps; ++n) {
    dynamics.advance();
    const double ux = dynamics.state().node_displacement(monitor).x;
    if ((previous > 0) != (ux > 0))
      crossings.push_back(dynamics.state().time - params.dt * ux / (ux - previous));
    previous = ux;
  }
  ASSERT_GE(crossings.size(), 8u);
  // Least-squares slope of crossing time over crossing index = half the period.
  const double n = static_cast<double>(crossings.size());
  double sk = 0, st = 0, skk = 0, skt = 0;
  for (std::size_t k = 0; k < crossings.size(); ++k)
    sk += k, st += crossings[k], skk += k * k, skt += k * crossings[k];
  const double half_period = (n * skt - sk * st) / (n * skk - sk * sk);
  const double f_measured = 1.0 / (2.0 * half_period);
  std::printf("[ free vibration ] modes: %.2f Hz, monitor zero crossings: %.2f Hz (%zu crossings)\n", f1,
              f_measured, crossings.size());
  EXPECT_NEAR(f_measured, f1, 0.005 * f1);
}

TEST(Modes, SlenderCantileverMatchesEulerBernoulli) {
  // Solid 10 x 10 x 200 mm: f_1 = (1.8751^2 / 2 pi) sqrt(E I / (rho A L^4)), shear and rotary inertia
  // corrections ~0.1 %; hex8 locking on 4 elements across stiffens by ~2 %.
  const double b = 0.010, L = 0.200;
  StructureParams params;
  const StructuralModel model(make_box_mesh(BoxMeshParams{{b, b, L}, {}, b / 4}), params);
  const SvkMaterial& m = params.material;
  const double f_eb = 1.8751 * 1.8751 / (2 * std::numbers::pi) *
                      std::sqrt(m.youngs_modulus * b * b * b * b / 12 / (m.density * b * b * L * L * L * L));
  ModesParams modes_params;
  modes_params.n_modes = 2;
  const ModesResult modes = natural_frequencies(model, modes_params);
  std::printf("[ modes ] Euler-Bernoulli %.2f Hz, hex8 %.2f Hz\n", f_eb, modes.frequencies_hz[0]);
  EXPECT_GT(modes.frequencies_hz[0], f_eb);
  EXPECT_LT(modes.frequencies_hz[0], 1.04 * f_eb);
}

/// Runs the small beam under a strong side load (tip deflection ~ 0.4 mm over 40 mm: rotations
/// ~1e-2, well into the geometrically nonlinear range), returning the displacement after each step.
std::vector<std::vector<double>> loaded_run(const StructuralModel& model, NewtonParams newton, int n_steps,
                                            SolverStatistics* statistics) {
  DynamicsParams params;
  params.dt = 1e-5;
  params.newton = newton;
  StructuralDynamics dynamics(model, params);
  std::vector<std::vector<double>> history;
  for (int n = 0; n < n_steps; ++n) {
    dynamics.advance();
    history.push_back(dynamics.state().displacement);
  }
  if (statistics) *statistics = dynamics.statistics();
  return history;
}

double relative_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double diff = 0.0, ref = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) diff += (a[k] - b[k]) * (a[k] - b[k]), ref += b[k] * b[k];
  return std::sqrt(diff / ref);
}

TEST(FactorReuse, MatchesFullNewtonWithinTolerance) {
  const StructuralModel model(make_box_mesh(small_beam()),
                              side_load(2.0e7, TimeCurve{{{0.0, 0.0}, {2e-4, 1.0}, {1e-3, 1.0}}}));
  NewtonParams newton;
  newton.residual_tolerance = 1e-8;
  newton.increment_tolerance = 1e-10;
  SolverStatistics reuse_stats, full_stats;
  const auto reuse = loaded_run(model, newton, 60, &reuse_stats);
  newton.reuse_factor = false;
  const auto full = loaded_run(model, newton, 60, &full_stats);
  double worst = 0.0;
  for (std::size_t n = 0; n < full.size(); ++n)
    worst = std::max(worst, relative_difference(reuse[n], full[n]));
  std::printf(
      "[ factor reuse ] factorisations %lld (reuse) vs %lld (full Newton), iterations %lld vs %lld, "
      "max relative difference %.2e\n",
      static_cast<long long>(reuse_stats.n_factorizations),
      static_cast<long long>(full_stats.n_factorizations), static_cast<long long>(reuse_stats.n_iterations),
      static_cast<long long>(full_stats.n_iterations), worst);
  // Both converge to the same discrete solution: the difference is at the increment tolerance's level.
  EXPECT_LT(worst, 1e-8);
  EXPECT_LT(reuse_stats.n_factorizations * 5, full_stats.n_factorizations);
  // The load is strong enough that the tangent matters: full Newton converges in fewer iterations.
  EXPECT_LT(full_stats.n_iterations, reuse_stats.n_iterations);
  const double tip = reuse.back()[3 * model.mesh().single_node("monitor")];
  EXPECT_GT(tip, 1e-4);
}

TEST(FactorPrecision, MixedPrecisionSolveDoesNotMoveConvergedSolution) {
  const StructuralModel model(make_box_mesh(small_beam()),
                              side_load(2.0e7, TimeCurve{{{0.0, 0.0}, {2e-4, 1.0}, {1e-3, 1.0}}}));
  NewtonParams newton;
  newton.residual_tolerance = 1e-8;
  newton.increment_tolerance = 1e-10;
  DynamicsParams mixed_params, double_params;
  mixed_params.dt = double_params.dt = 1e-5;
  mixed_params.newton = double_params.newton = newton;
  double_params.cholesky.mixed_precision_solve = false;
  StructuralDynamics mixed(model, mixed_params), exact(model, double_params);
  ASSERT_TRUE(mixed.factor().mixed_precision());
  ASSERT_FALSE(exact.factor().mixed_precision());
  double worst = 0.0;
  for (int n = 0; n < 40; ++n) {
    mixed.advance();
    exact.advance();
    worst = std::max(worst, relative_difference(mixed.state().displacement, exact.state().displacement));
  }
  EXPECT_LT(worst, 1e-8);
}

TEST(Newton, FailureReportsStepTimeAndResidualHistory) {
  const StructuralModel model(make_box_mesh(small_beam()), side_load(1.0e6, TimeCurve::constant(1.0)));
  DynamicsParams params;
  params.dt = 1e-5;
  params.newton.max_iterations = 1;
  params.newton.residual_tolerance = 1e-14;
  StructuralDynamics dynamics(model, params);
  try {
    dynamics.solve_step();
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("did not converge in step 1 (t = 1e-05 s) after 1 iterations"), std::string::npos)
        << message;
    EXPECT_NE(message.find("relative residuals"), std::string::npos) << message;
    EXPECT_NE(message.find("increments"), std::string::npos) << message;
  }
  EXPECT_EQ(dynamics.state().step, 0);  // committed state untouched
  EXPECT_FALSE(dynamics.has_trial());
}

TEST(StructuralDynamics, EnergyBalanceHoldsWithoutNumericalDissipation) {
  // rho_inf = 1 is the trapezoidal rule: no numerical dissipation, so the external work (trapezoid
  // rule) equals kinetic + strain energy up to the time-discretisation error of the work integral.
  const StructuralModel model(make_box_mesh(small_beam()),
                              side_load(1.0e6, TimeCurve{{{0.0, 0.0}, {2e-4, 1.0}, {3e-4, 0.0}}}));
  DynamicsParams params;
  params.dt = 2e-6;
  params.rho_inf = 1.0;
  params.newton.residual_tolerance = 1e-8;
  StructuralDynamics dynamics(model, params);
  double max_energy = 0.0;
  for (int n = 0; n < 300; ++n) {
    dynamics.advance();
    const StructureState& s = dynamics.state();
    max_energy = std::max(max_energy, s.kinetic_energy + s.strain_energy);
  }
  const StructureState& s = dynamics.state();
  ASSERT_GT(s.time, 3e-4);  // load removed: free oscillation with constant energy
  EXPECT_GT(s.external_work, 0.0);
  EXPECT_NEAR(s.kinetic_energy + s.strain_energy, s.external_work, 1e-3 * max_energy);
}

TEST(StructuralDynamics, RetriedStepFromSavedStateReproducesSolution) {
  const StructuralModel model(make_box_mesh(small_beam()), side_load(1.0e6, TimeCurve::constant(1.0)));
  DynamicsParams params;
  params.dt = 1e-5;
  params.newton.residual_tolerance = 1e-10;
  params.newton.increment_tolerance = 1e-12;
  StructuralDynamics dynamics(model, params);
  for (int n = 0; n < 3; ++n) dynamics.advance();
  const std::int32_t monitor = model.mesh().single_node("monitor");
  std::vector<double> interface(model.n_full_dofs(), 0.0);
  const auto first = dynamics.solve_step(interface).iterations;
  const std::vector<double> d_first = dynamics.trial().displacement;
  interface[3 * monitor] = 50.0;  // an extra 50 N on the monitor node along +x
  dynamics.solve_step(interface);
  const double pushed = dynamics.trial().node_displacement(monitor).x;
  interface[3 * monitor] = 0.0;
  dynamics.solve_step(interface);
  EXPECT_GT(first, 0);
  EXPECT_GT(pushed, d_first[3 * monitor]);
  EXPECT_LT(relative_difference(dynamics.trial().displacement, d_first), 1e-11);
  EXPECT_EQ(dynamics.state().step, 3);
  dynamics.commit_step();
  EXPECT_EQ(dynamics.state().step, 4);
  EXPECT_DOUBLE_EQ(dynamics.state().time, 4e-5);
}

TEST(RayleighDamping, MassProportionalDampingGivesModalDampingRatio) {
  // C = alpha M damps mode 1 with zeta_1 = alpha / (2 omega_1). Released from the static deflection,
  // the logarithmic decrement of successive maxima of u_x must give zeta_1 (within 5 %; higher modes
  // and the integrator's own dissipation perturb it slightly).
  const Mesh mesh = make_box_mesh(small_beam());
  const StructuralModel loaded(mesh, side_load(1.0e5, TimeCurve::constant(1.0)));
  std::vector<double> f(loaded.n_full_dofs());
  loaded.external_force(0.0, f);
  const std::vector<double> d0 = linear_static_displacement(loaded, f);
  StructureParams params = paper_beam_params();
  params.surface_loads.clear();
  const StructuralModel undamped(mesh, params);
  ModesParams modes_params;
  modes_params.n_modes = 1;
  const double omega_1 = 2 * std::numbers::pi * natural_frequencies(undamped, modes_params).frequencies_hz[0];
  const double zeta = 0.02;
  params.rayleigh.mass = 2 * zeta * omega_1;
  const StructuralModel model(mesh, params);
  DynamicsParams time;
  time.dt = 2 * std::numbers::pi / omega_1 / 200;
  StructuralDynamics dynamics(model, time);
  dynamics.set_initial_state(d0, {});
  const std::int32_t monitor = mesh.single_node("monitor");
  std::vector<double> maxima;
  double u_prev2 = 0.0, u_prev = dynamics.state().node_displacement(monitor).x;
  for (int n = 0; n < 200 * 5; ++n) {
    dynamics.advance();
    const double u = dynamics.state().node_displacement(monitor).x;
    if (n > 0 && u_prev > u_prev2 && u_prev >= u && u_prev > 0) maxima.push_back(u_prev);
    u_prev2 = u_prev, u_prev = u;
  }
  ASSERT_GE(maxima.size(), 4u);
  const double delta = std::log(maxima[0] / maxima[3]) / 3.0;
  const double zeta_measured = delta / std::sqrt(4 * std::numbers::pi * std::numbers::pi + delta * delta);
  std::printf("[ rayleigh ] zeta_1 = %.4f, from the decay %.4f\n", zeta, zeta_measured);
  EXPECT_NEAR(zeta_measured, zeta, 0.05 * zeta);
}

TEST(Runner, ObserverSeesEveryStepOfTheMonitor) {
  const StructuralModel model(make_box_mesh(small_beam()), side_load(1.0e6, paper_excitation_curve()));
  DynamicsParams params;
  params.dt = 1e-5;
  const std::int32_t monitor = model.mesh().single_node("monitor");
  std::vector<double> times, ux;
  const RunSummary summary = run_structure(model, params, 20, [&](const StepView& view) {
    times.push_back(view.state.time);
    ux.push_back(view.displacement(monitor).x);
  });
  ASSERT_EQ(times.size(), 21u);
  EXPECT_EQ(times.front(), 0.0);
  EXPECT_DOUBLE_EQ(times.back(), 2e-4);
  EXPECT_EQ(ux.front(), 0.0);
  EXPECT_GT(ux.back(), 0.0);  // pushed along +x
  EXPECT_EQ(summary.n_steps, 20);
  EXPECT_GT(summary.factor_nonzeros, 0);
}

}  // namespace
}  // namespace pdamp::fem
