#pragma once
// Closed-form results of the linear spring-dashpot with tension cut-off for a head-on impact, used to check
// time steps and to verify the integrator. With overlap s = -g_N, m_eff s'' + d_N s' + k_N s = 0 from s = 0,
// s' = v0; zeta = d_N / (2 sqrt(k_N m_eff)) = |ln e| / sqrt(ln(e)^2 + pi^2), omega_0 = sqrt(k_N / m_eff),
// omega_d = omega_0 sqrt(1 - zeta^2). The repulsion k s + d s' reaches zero (the cut-off) at
//   omega_d t_f = pi - atan( 2 zeta sqrt(1 - zeta^2) / (1 - 2 zeta^2) )            (zeta < 1/sqrt 2)
// while the overlap s(t_f) is still positive; the bodies then separate freely. Hence the measured restitution
//   e_eff = exp(-zeta omega_0 t_f) | cos(omega_d t_f) - zeta / sqrt(1 - zeta^2) sin(omega_d t_f) |  > e,
// and the touching time t_f + s(t_f) / |s'(t_f)|.
#include <cmath>
#include <numbers>

#include "dem/contact_law.hpp"

namespace pdamp::dem {

struct HeadOnImpact {
  double force_duration;    ///< t_f, while the repulsion is positive [s]
  double contact_duration;  ///< while g_N <= 0 [s]
  double restitution;       ///< rebound speed / impact speed (independent of the impact speed)
};

/// Exact head-on impact of the model for damping factor beta (ContactLaw::damping_factor).
inline HeadOnImpact head_on_impact(double k_n, double m_eff, double beta) {
  const double omega0 = std::sqrt(k_n / m_eff);
  const double zeta = 0.5 * beta;
  PDAMP_REQUIRE(zeta < std::numbers::sqrt2 / 2.0, "head_on_impact: damping ratio {} >= 1/sqrt(2)", zeta);
  const double root = std::sqrt(1.0 - zeta * zeta);
  const double omega_d = omega0 * root;
  const double phase = std::numbers::pi - std::atan(2.0 * zeta * root / (1.0 - 2.0 * zeta * zeta));
  const double t_f = phase / omega_d;
  const double decay = std::exp(-zeta * omega0 * t_f);
  // Per unit impact speed: s(t) = e^{-zeta w0 t} sin(w_d t) / w_d, s'(t) = e^{-zeta w0 t}(cos - zeta/root
  // sin).
  const double overlap = decay * std::sin(phase) / omega_d;
  const double rate = decay * (std::cos(phase) - zeta / root * std::sin(phase));
  return HeadOnImpact{t_f, t_f + overlap / std::abs(rate), std::abs(rate)};
}

}  // namespace pdamp::dem
