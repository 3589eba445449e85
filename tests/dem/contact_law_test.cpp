// Single contacts against closed-form results: head-on and oblique impacts, rolling, adhesion.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>

#include "dem/contact_theory.hpp"
#include "dem_fixtures.hpp"

namespace pdamp::dem {
namespace {

using namespace testing;

constexpr double kRadius = 0.5e-3;

struct ImpactMeasurement {
  double restitution = 0.0;
  double contact_duration = 0.0;
};

/// Two equal spheres meet head-on at relative speed v0; returns the rebound ratio and the touching time.
ImpactMeasurement measure_pair_impact(double e, double dt) {
  const double v0 = 0.2;
  ParticleInit a{0, {-kRadius - 1e-7, 0, 0}, {0.5 * v0, 0, 0}, {}, kRadius};
  ParticleInit b{1, {kRadius + 1e-7, 0, 0}, {-0.5 * v0, 0, 0}, {}, kRadius};
  DemSystem system(make_params(make_law(e, 0.0), dt), make_store({a, b}), {});
  int touching_steps = 0;
  for (int s = 0; s < 200000; ++s) {
    system.step();
    const auto& x = system.particles().position;
    const double gap = (x[system.index_of(1)].x - x[system.index_of(0)].x) - 2.0 * kRadius;
    if (gap <= 0.0) ++touching_steps;
    if (touching_steps > 0 && gap > 1e-7) break;
  }
  const auto& v = system.particles().velocity;
  return {(v[system.index_of(1)].x - v[system.index_of(0)].x) / v0, touching_steps * dt};
}

/// A sphere hits a fixed wall head-on at v0 (m_eff = m).
ImpactMeasurement measure_wall_impact(double e, double dt) {
  const double v0 = 0.2;
  ParticleInit a{0, {0, 0, kRadius + 1e-7}, {0, 0, -v0}, {}, kRadius};
  DemSystem system(make_params(make_law(e, 0.0), dt), make_store({a}), {make_wall("floor", {}, {0, 0, 1})});
  int touching_steps = 0;
  for (int s = 0; s < 200000; ++s) {
    system.step();
    const double gap = system.particles().position[0].z - kRadius;
    if (gap <= 0.0) ++touching_steps;
    if (touching_steps > 0 && gap > 1e-7) break;
  }
  return {system.particles().velocity[0].z / v0, touching_steps * dt};
}

class HeadOnImpact : public ::testing::TestWithParam<double> {};

TEST_P(HeadOnImpact, PairRestitutionAndDurationMatchDampedOscillatorWithCutoff) {
  const double e = GetParam();
  const double m_eff = 0.5 * sphere_mass(kRadius);
  const auto exact = head_on_impact(kStiffness, m_eff, damping_factor_from_restitution(e));
  const double dt = exact.contact_duration / 5000.0;
  const ImpactMeasurement measured = measure_pair_impact(e, dt);
  // The cut-off releases the bodies before the overlap closes, so the model's restitution exceeds e.
  EXPECT_GT(exact.restitution, e);
  EXPECT_NEAR(measured.restitution, exact.restitution, 1e-3 * exact.restitution);
  EXPECT_NEAR(measured.contact_duration, exact.contact_duration, 2e-3 * exact.contact_duration);
}

TEST_P(HeadOnImpact, WallRestitutionAndDurationUseParticleMass) {
  const double e = GetParam();
  const auto exact = head_on_impact(kStiffness, sphere_mass(kRadius), damping_factor_from_restitution(e));
  const double dt = exact.contact_duration / 5000.0;
  const ImpactMeasurement measured = measure_wall_impact(e, dt);
  EXPECT_NEAR(measured.restitution, exact.restitution, 1e-3 * exact.restitution);
  EXPECT_NEAR(measured.contact_duration, exact.contact_duration, 2e-3 * exact.contact_duration);
}

INSTANTIATE_TEST_SUITE_P(Restitution, HeadOnImpact, ::testing::Values(0.2, 0.4, 0.8));

TEST(ContactTheory, UndampedContactIsHalfPeriod) {
  const auto exact = head_on_impact(kStiffness, 1e-6, 0.0);
  EXPECT_NEAR(exact.contact_duration, std::numbers::pi * std::sqrt(1e-6 / kStiffness), 1e-15);
  EXPECT_NEAR(exact.restitution, 1.0, 1e-12);
}

TEST(ObliqueImpact, GrossSlidingMatchesRigidBodyImpulseTheory) {
  const double mu = 0.1, e = 0.4, v0 = 0.2;
  const double theta = 60.0 * std::numbers::pi / 180.0;  // from the wall normal
  const double v_n = v0 * std::cos(theta), v_t = v0 * std::sin(theta);
  ParticleInit a{0, {0, 0, kRadius + 1e-7}, {v_t, 0, -v_n}, {}, kRadius};
  const auto exact = head_on_impact(kStiffness, sphere_mass(kRadius), damping_factor_from_restitution(e));
  DemSystem system(make_params(make_law(e, mu), exact.contact_duration / 5000.0), make_store({a}),
                   {make_wall("floor", {}, {0, 0, 1})});
  bool touched = false;
  for (int s = 0; s < 200000; ++s) {
    system.step();
    const double gap = system.particles().position[0].z - kRadius;
    touched = touched || gap <= 0.0;
    if (touched && gap > 1e-7) break;
  }
  const Vec3 v = system.particles().velocity[0];
  const Vec3 w = system.particles().angular_velocity[0];
  const double e_n = v.z / v_n;
  const double e_t_theory = 1.0 - mu * (1.0 + e_n) / std::tan(theta);
  EXPECT_NEAR(v.x / v_t, e_t_theory, 1e-2 * e_t_theory);
  // Friction at the bottom opposes +x sliding, so the sphere spins about +y.
  const double spin_theory = 2.5 * mu * (1.0 + e_n) * v_n / kRadius;
  EXPECT_NEAR(w.y, spin_theory, 1e-2 * spin_theory);
  EXPECT_NEAR(w.x, 0.0, 1e-9 * spin_theory);
}

TEST(Rolling, SlidingSphereStartsRollingAtTwoSeventhsTime) {
  const double mu = 0.3, g = 9.81, v0 = 0.1, dt = 1e-6;
  const double m = sphere_mass(kRadius);
  const double rest_height = kRadius - m * g / kStiffness;
  ParticleInit a{0, {0, 0, rest_height}, {v0, 0, 0}, {}, kRadius};
  DemSystem system(make_params(make_law(0.4, mu), dt, {0, 0, -g}), make_store({a}),
                   {make_wall("floor", {}, {0, 0, 1})});
  const double t_roll = 2.0 * v0 / (7.0 * mu * g);
  double t_measured = -1.0;
  while (system.time() < 2.0 * t_roll) {
    system.step();
    const Vec3 v = system.particles().velocity[0];
    const Vec3 w = system.particles().angular_velocity[0];
    const double slip = v.x - w.y * kRadius;
    if (t_measured < 0.0 && slip < 1e-3 * v0) t_measured = system.time();
  }
  EXPECT_NEAR(t_measured, t_roll, 1e-2 * t_roll);
  EXPECT_NEAR(system.particles().velocity[0].x, 5.0 / 7.0 * v0, 1e-2 * 5.0 / 7.0 * v0);
}

// The explicit scheme's stability limit for the tangential spring-dashpot acting on a sphere's rotation
// (docs/prepare.md, "The phases' time steps"). A sphere resting on a wall and sticking there has a slip mode,
// s = x - r theta: both its mass and its rotational inertia (0.4 m r^2) move against k_T and d_T, so
// s'' = -(k_T s + d_T s') (1/m + r^2/I), omega_t^2 = 3.5 k_T / m, and the damping ratio is
// zeta_t = 3.5 d_T / (2 m omega_t), 0.57 for e = 0.4 (the normal mode's is 0.28). The velocity Verlet step
// evaluates the dashpot with the half-step velocity, so for this mode it is leapfrog with a lagged damping,
// stable for dt omega < 2 (sqrt(1 + zeta^2) - zeta): here dt < 0.676 sqrt(m / k_N), less than half the
// normal mode's limit (1.52 sqrt(m / k_N)). 5 % below the limit a small slip dies out; 5 % above it grows
// by 1.20 per step, as the leapfrog's amplification predicts, until the Coulomb limit holds it and the
// contact slides. This is why a packing at rest, whose spheres are held in rotation by five or six such
// contacts, needs a finer step than the head-on contact time suggests.
TEST(Stability, TheSlipModeOfASphereOnAWallHasTheDampedLeapfrogsLimit) {
  const double g = 9.81, e = 0.4, mu = 10.0;  // mu large: the slip stays stuck while it grows
  const ContactLaw law = make_law(e, mu);
  const double m = sphere_mass(kRadius);
  const double omega_t = std::sqrt(3.5 * law.tangential_stiffness / m);
  const double zeta_t = 3.5 * normal_damping(law, m) / (2.0 * m * omega_t);
  EXPECT_NEAR(zeta_t, 0.5702, 1e-3);
  const double dt_limit = 2.0 * (std::sqrt(1.0 + zeta_t * zeta_t) - zeta_t) / omega_t;
  // The slip's amplification per step in the linear range (steps 10 to 40), and the largest slip of steps 90
  // to 99, against the initial slip.
  struct Growth {
    double per_step = 0.0, after_100 = 0.0;
  };
  auto slip_growth = [&](double dt) {
    const double v0 = 1e-7;
    const double rest_height = kRadius - m * g / law.normal_stiffness;
    ParticleInit a{0, {0, 0, rest_height}, {v0, 0, 0}, {}, kRadius};
    DemSystem system(make_params(law, dt, {0, 0, -g}), make_store({a}), {make_wall("floor", {}, {0, 0, 1})});
    Growth out;
    double at_10 = 0.0;
    for (int s = 1; s <= 100; ++s) {
      system.step();
      const Vec3 v = system.particles().velocity[0];
      const Vec3 w = system.particles().angular_velocity[0];
      const double slip = std::abs(v.x - w.y * kRadius);
      if (s == 10) at_10 = slip;
      if (s == 40) out.per_step = std::pow(slip / at_10, 1.0 / 30.0);
      if (s >= 90) out.after_100 = std::max(out.after_100, slip / v0);
    }
    return out;
  };
  // The leapfrog's amplification of this mode: the largest root of l^2 - (2 - h^2 - 2 zeta h) l + 1 - 2 zeta
  // h, h = dt omega_t.
  auto predicted = [&](double dt) {
    const double h = dt * omega_t, trace = 2.0 - h * h - 2.0 * zeta_t * h, det = 1.0 - 2.0 * zeta_t * h;
    const std::complex<double> root = std::sqrt(std::complex<double>(trace * trace - 4.0 * det));
    return std::max(std::abs(0.5 * (trace + root)), std::abs(0.5 * (trace - root)));
  };
  const Growth below = slip_growth(0.95 * dt_limit), above = slip_growth(1.05 * dt_limit);
  EXPECT_LT(below.after_100, 1e-3) << "5 % below the limit the slip dies out";
  EXPECT_GT(above.after_100, 1e3) << "5 % above the limit the slip grows";
  EXPECT_NEAR(above.per_step, predicted(1.05 * dt_limit), 0.01 * predicted(1.05 * dt_limit));
  EXPECT_NEAR(below.per_step, predicted(0.95 * dt_limit), 0.02 * predicted(0.95 * dt_limit));
  std::printf(
      "dt limit %.4g s (%.4f sqrt(m/k_N)); per step: %.4f (predicted %.4f) at 0.95, %.4f (%.4f) at 1.05; "
      "slip "
      "after 100 steps x %.3g and x %.3g\n",
      dt_limit, dt_limit * std::sqrt(law.normal_stiffness / m), below.per_step, predicted(0.95 * dt_limit),
      above.per_step, predicted(1.05 * dt_limit), below.after_100, above.after_100);
}

TEST(RollingResistance, RollingSphereDeceleratesAtFiveSeventhsMuRG) {
  const double mu = 0.5, mu_r = 0.02, g = 9.81, v0 = 0.05, dt = 1e-6;
  const double m = sphere_mass(kRadius);
  ContactLaw law = make_law(0.4, mu);
  law.rolling_friction = mu_r;
  ParticleInit a{0, {0, 0, kRadius - m * g / kStiffness}, {v0, 0, 0}, {0, v0 / kRadius, 0}, kRadius};
  DemSystem system(make_params(law, dt, {0, 0, -g}), make_store({a}), {make_wall("floor", {}, {0, 0, 1})});
  // Let the rolling spring load up, then measure the mean deceleration over a window.
  while (system.time() < 2e-3) system.step();
  const double t0 = system.time(), u0 = system.particles().velocity[0].x;
  while (system.time() < 8e-3) system.step();
  const double deceleration = (u0 - system.particles().velocity[0].x) / (system.time() - t0);
  const double theory = 5.0 / 7.0 * mu_r * g;
  EXPECT_NEAR(deceleration, theory, 1e-2 * theory);
}

TEST(Adhesion, SlowSeparationPullsWithDmtPullOffForce) {
  const double gamma = 0.085, d_adh = 1e-6, u = 1e-4, dt = 1e-7;
  ContactLaw law = make_law(0.4, 0.4);
  law.surface_energy = gamma;
  law.adhesion_distance = d_adh;
  const double r_b = 0.3e-3;
  ParticleInit a{0, {0, 0, 0}, {}, {}, kRadius, true};
  ParticleInit b{1, {kRadius + r_b - 1e-6, 0, 0}, {u, 0, 0}, {}, r_b, true};
  DemSystem system(make_params(law, dt), make_store({a, b}), {});
  double max_pull = 0.0;
  bool snapped = false;
  for (int s = 0; s < 400000 && !snapped; ++s) {
    system.step();
    const Index ia = system.index_of(0), ib = system.index_of(1);
    max_pull = std::max(max_pull, -system.particles().force[ib].x);
    const auto& x = system.particles().position;
    snapped = norm(x[ib] - x[ia]) - (kRadius + r_b) > d_adh;
  }
  ASSERT_TRUE(snapped);
  EXPECT_LT(std::abs(system.energy().closure()), 1e-3 * system.energy().dissipated_total());
  const double f_po = 4.0 * std::numbers::pi * gamma * kRadius * r_b / (kRadius + r_b);
  EXPECT_NEAR(max_pull, f_po, 1e-2 * f_po);
  // The hysteresis loss: the snap-off releases F_po d_adh / 2 (up to the trapezoid rule's O(dt) step terms).
  EXPECT_NEAR(system.energy().dissipated_adhesion, 0.5 * f_po * d_adh, 1e-3 * f_po * d_adh);
  EXPECT_NEAR(system.particles().force[system.index_of(1)].x, 0.0, 1e-15);
}

TEST(Adhesion, WallPullOffUsesParticleRadius) {
  const double gamma = 0.085, d_adh = 1e-6, u = 1e-4, dt = 1e-7;
  ContactLaw law = make_law(0.4, 0.4);
  law.surface_energy = gamma;
  law.adhesion_distance = d_adh;
  ParticleInit a{0, {0, 0, kRadius - 1e-6}, {0, 0, u}, {}, kRadius, true};
  DemSystem system(make_params(law, dt), make_store({a}), {make_wall("floor", {}, {0, 0, 1})});
  double max_pull = 0.0;
  for (int s = 0; s < 400000; ++s) {
    system.step();
    max_pull = std::max(max_pull, -system.particles().force[0].z);
  }
  const double f_po = 4.0 * std::numbers::pi * gamma * kRadius;
  EXPECT_NEAR(max_pull, f_po, 1e-2 * f_po);
  EXPECT_NEAR(system.wall_force(0).z, 0.0, 1e-15);
}

TEST(ContactLaw, CoulombLimitHoldsAndHistoryResetsOnSlip) {
  ContactLaw law = make_law(0.4, 0.3);
  ContactHistory history;
  ContactGeometry geo{{0, 0, 1}, -1e-6, {1.0, 0, 0}, {}, 0.5e-3, 0.5e-3, normal_damping(law, 1e-6), 0.25e-3};
  const ContactResult r = evaluate_contact<false, false, true>(geo, law, history, nullptr, -1e-6, 1e-6);
  const double normal = -r.force_on_i.z;
  const double tangential = std::hypot(r.force_on_i.x, r.force_on_i.y);
  EXPECT_NEAR(tangential, 0.3 * normal, 1e-12 * normal);
  // After the reset, spring plus dashpot carry exactly the Coulomb force.
  const double damping = geo.damping;
  EXPECT_NEAR(-(law.tangential_stiffness * history.tangential.x + damping * 1.0), r.force_on_i.x,
              1e-12 * normal);
}

TEST(ContactLaw, HistoryIsRotatedIntoTangentPlaneWithoutChangingLength) {
  const Vec3 history{1.0, 2.0, 0.0};
  const Vec3 n = Vec3{0.0, 1.0, 1.0} / std::sqrt(2.0);
  const Vec3 rotated = rotate_history_into_plane(history, n);
  EXPECT_NEAR(dot(rotated, n), 0.0, 1e-15);
  EXPECT_NEAR(norm(rotated), norm(history), 1e-14);
}

TEST(ContactLaw, StiffnessRuleMatchesSpecFormula) {
  // k_N = max(8 pi rho V^2 r_max / c_g^2, 4 pi gamma / c_g)
  const double k = stiffness_from_penetration_rule(0.055, 0.35, 0.707385e-3, 8000.0, 0.0);
  EXPECT_NEAR(k, 8.0 * std::numbers::pi * 8000.0 * 0.35 * 0.35 * 0.707385e-3 / (0.055 * 0.055), 1e-9);
  EXPECT_NEAR(stiffness_from_penetration_rule(0.055, 0.0, 1e-3, 8000.0, 0.085),
              4.0 * std::numbers::pi * 0.085 / 0.055, 1e-12);
  EXPECT_NEAR(damping_factor_from_restitution(0.0), 2.0, 0.0);
  EXPECT_NEAR(tangential_stiffness_from_poisson(1.0, 0.27), 0.73 / 0.865, 1e-15);
}

}  // namespace
}  // namespace pdamp::dem
