#pragma once
// Generalized-alpha time integration of Chung and Hulbert (1993), J. Appl. Mech. 60:371-375, in the
// form of docs/model.md section 3. These scalar update formulas are the single definition of the method:
// the finite-element solver applies them DOF by DOF, and the 1-DOF tests call them directly.
#include "core/error.hpp"

namespace pdamp::fem {

/// The method's parameters, from the spectral radius at infinite frequency rho_inf in [0, 1]:
///   alpha_m = (2 rho_inf - 1)/(rho_inf + 1),   alpha_f = rho_inf/(rho_inf + 1),
///   beta = (1 - alpha_m + alpha_f)^2 / 4,       gamma = 1/2 - alpha_m + alpha_f.
/// The balance equation is taken at the weighted points
///   M [(1-alpha_m) a_{n+1} + alpha_m a_n] + (1-alpha_f) F_int(d_{n+1}) + alpha_f F_int(d_n)
///       = (1-alpha_f) F_ext(t_{n+1}) + alpha_f F_ext(t_n).
struct GeneralizedAlpha {
  double rho_inf = 0.8;
  double alpha_m = 1.0 / 3.0;
  double alpha_f = 4.0 / 9.0;
  double beta = 0.308641975308642;
  double gamma = 0.611111111111111;

  static GeneralizedAlpha from_spectral_radius(double rho_inf) {
    PDAMP_REQUIRE(rho_inf >= 0.0 && rho_inf <= 1.0, "time.rho_inf: {}, must be in [0, 1]", rho_inf);
    GeneralizedAlpha g;
    g.rho_inf = rho_inf;
    g.alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
    g.alpha_f = rho_inf / (rho_inf + 1.0);
    g.beta = 0.25 * (1.0 - g.alpha_m + g.alpha_f) * (1.0 - g.alpha_m + g.alpha_f);
    g.gamma = 0.5 - g.alpha_m + g.alpha_f;
    return g;
  }

  /// The part of d_{n+1} known at the start of the step: d_n + dt v_n + dt^2 (1/2 - beta) a_n [m].
  double displacement_known(double d_n, double v_n, double a_n, double dt) const {
    return d_n + dt * v_n + dt * dt * (0.5 - beta) * a_n;
  }
  /// a_{n+1} from d_{n+1} (inverse of the Newmark displacement update):
  ///   a_{n+1} = (d_{n+1} - d_n - dt v_n - dt^2 (1/2 - beta) a_n) / (beta dt^2).
  double acceleration(double d_next, double d_n, double v_n, double a_n, double dt) const {
    return (d_next - displacement_known(d_n, v_n, a_n, dt)) / (beta * dt * dt);
  }
  /// d_{n+1} = d_n + dt v_n + dt^2 [(1/2 - beta) a_n + beta a_{n+1}].
  double displacement(double d_n, double v_n, double a_n, double a_next, double dt) const {
    return displacement_known(d_n, v_n, a_n, dt) + beta * dt * dt * a_next;
  }
  /// v_{n+1} = v_n + dt [(1 - gamma) a_n + gamma a_{n+1}].
  double velocity(double v_n, double a_n, double a_next, double dt) const {
    return v_n + dt * ((1.0 - gamma) * a_n + gamma * a_next);
  }
  /// Weighted acceleration of the balance equation: (1 - alpha_m) a_{n+1} + alpha_m a_n.
  double weighted_acceleration(double a_n, double a_next) const {
    return (1.0 - alpha_m) * a_next + alpha_m * a_n;
  }
  /// Weighted value of any quantity at t_{n+1-alpha_f}: (1 - alpha_f) x_{n+1} + alpha_f x_n.
  double weighted_force(double x_n, double x_next) const { return (1.0 - alpha_f) * x_next + alpha_f * x_n; }

  /// d(weighted acceleration)/d(d_{n+1}) = (1 - alpha_m)/(beta dt^2): the mass factor of K_eff [1/s^2].
  double mass_coefficient(double dt) const { return (1.0 - alpha_m) / (beta * dt * dt); }
  /// d(weighted velocity)/d(d_{n+1}) = (1 - alpha_f) gamma/(beta dt): the damping factor of K_eff [1/s].
  double damping_coefficient(double dt) const { return (1.0 - alpha_f) * gamma / (beta * dt); }
  /// d(weighted internal force)/d(d_{n+1}) = (1 - alpha_f) K_T: the stiffness factor of K_eff.
  double stiffness_coefficient() const { return 1.0 - alpha_f; }
};

}  // namespace pdamp::fem
