// Generalized-alpha on the 1-DOF oscillator u'' + omega^2 u = 0, through the same update formulas
// (fem/generalized_alpha.hpp) the finite-element solver applies per DOF.
#include "fem/generalized_alpha.hpp"

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <numbers>

namespace pdamp::fem {
namespace {

struct OscillatorState {
  double d, v, a;
};

/// One step of M [(1-am) a1 + am a0] + (1-af) K d1 + af K d0 = 0 with M = 1, K = omega^2: linear in d1,
/// so the Newton iteration of the FE solver converges in one step; solved here in closed form.
OscillatorState step(const GeneralizedAlpha& m, double omega, double dt, const OscillatorState& s) {
  const double k = omega * omega;
  const double c = m.mass_coefficient(dt);
  const double known = m.displacement_known(s.d, s.v, s.a, dt);
  const double d1 = (c * known - m.alpha_m * s.a - k * m.alpha_f * s.d) / (c + k * m.stiffness_coefficient());
  const double a1 = m.acceleration(d1, s.d, s.v, s.a, dt);
  return {d1, m.velocity(s.v, s.a, a1, dt), a1};
}

double spectral_radius(const GeneralizedAlpha& m, double omega_dt) {
  Eigen::Matrix3d A;
  for (int j = 0; j < 3; ++j) {
    const OscillatorState e{j == 0 ? 1.0 : 0.0, j == 1 ? 1.0 : 0.0, j == 2 ? 1.0 : 0.0};
    const OscillatorState s = step(m, omega_dt, 1.0, e);
    A.col(j) << s.d, s.v, s.a;
  }
  return A.eigenvalues().cwiseAbs().maxCoeff();
}

TEST(GeneralizedAlpha, ParametersFromRhoInfMatchModelSpec) {
  const GeneralizedAlpha m = GeneralizedAlpha::from_spectral_radius(0.8);
  EXPECT_NEAR(m.alpha_m, 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(m.alpha_f, 4.0 / 9.0, 1e-15);
  EXPECT_NEAR(m.beta, 0.308641975308642, 1e-14);
  EXPECT_NEAR(m.gamma, 0.611111111111111, 1e-14);
  EXPECT_THROW(GeneralizedAlpha::from_spectral_radius(1.2), Error);
}

TEST(GeneralizedAlpha, SpectralRadiusTendsToRhoInf) {
  for (const double rho : {0.0, 0.5, 0.8, 1.0}) {
    const GeneralizedAlpha m = GeneralizedAlpha::from_spectral_radius(rho);
    EXPECT_NEAR(spectral_radius(m, 1e8), rho, 1e-5) << "rho_inf = " << rho;
    // Unconditionally stable, and the radius falls monotonically toward rho_inf.
    double previous = 1.0;
    for (const double omega_dt : {0.01, 0.1, 1.0, 10.0, 100.0, 1e4}) {
      const double r = spectral_radius(m, omega_dt);
      EXPECT_LE(r, previous + 1e-6) << "rho_inf = " << rho << ", omega dt = " << omega_dt;
      previous = r;
    }
  }
  // Little dissipation at resolved frequencies: rho(omega dt = 0.01) ~ 1.
  EXPECT_GT(spectral_radius(GeneralizedAlpha::from_spectral_radius(0.8), 0.01), 1.0 - 1e-6);
}

TEST(GeneralizedAlpha, ConvergesAtSecondOrder) {
  const double omega = 2 * std::numbers::pi;
  const GeneralizedAlpha m = GeneralizedAlpha::from_spectral_radius(0.8);
  double errors[3];
  for (int level = 0; level < 3; ++level) {
    const double dt = 0.01 / (1 << level);
    OscillatorState s{1.0, 0.0, -omega * omega};
    // At t = 1.25 the exact solution crosses zero, so the error is first order in the phase error
    // (at t = 1 it sits at a maximum, where the phase error enters squared).
    const int n = static_cast<int>(std::lround(1.25 / dt));
    for (int k = 0; k < n; ++k) s = step(m, omega, dt, s);
    errors[level] = std::abs(s.d - std::cos(omega * 1.25));
  }
  for (int level = 1; level < 3; ++level) {
    const double order = std::log2(errors[level - 1] / errors[level]);
    EXPECT_NEAR(order, 2.0, 0.05) << "level " << level;
  }
}

TEST(GeneralizedAlpha, ReproducesExactDiscreteReference) {
  // rho_inf = 0.8, omega = 2 pi, u0 = 1, v0 = 0, a0 = -omega^2, dt = 0.05, 200 steps.
  const double omega = 2 * std::numbers::pi;
  const GeneralizedAlpha m = GeneralizedAlpha::from_spectral_radius(0.8);
  OscillatorState s{1.0, 0.0, -omega * omega};
  for (int k = 0; k < 200; ++k) s = step(m, omega, 0.05, s);
  EXPECT_NEAR(s.d, 0.8580509102, 1e-8);
  EXPECT_NEAR(s.v, 3.2104046366, 1e-8);
  EXPECT_NEAR(s.a, -33.1108320315, 1e-8);
}

}  // namespace
}  // namespace pdamp::fem
