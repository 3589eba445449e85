#pragma once
// The powder's contact law (MODEL.md section 2): linear spring-dashpot in the normal direction with a
// tension cut-off, tangential spring-dashpot on a gap history with a Coulomb limit, regularised DMT
// adhesion with hysteresis, and optional rolling resistance. One pure kernel evaluates a contact from its
// geometry; its history is passed in explicitly. The same kernel serves particle-particle and
// particle-wall contacts (walls: r_j = 0, m_eff = m_i, r_eff = r_i).
#include <cmath>
#include <cstdint>
#include <numbers>

#include "core/error.hpp"
#include "core/vec3.hpp"

namespace pdamp::dem {

/// Material parameters of the contact law. Built once from the validated configuration.
struct ContactLaw {
  double normal_stiffness = 0.0;      ///< k_N [N/m]
  double tangential_stiffness = 0.0;  ///< k_T = (1 - nu)/(1 - nu/2) k_N [N/m]
  double damping_factor = 0.0;        ///< beta: d_N = beta sqrt(k_N m_eff) [-]
  double friction = 0.0;              ///< mu [-]
  double surface_energy = 0.0;        ///< gamma [J/m^2]; 0 switches adhesion off
  double adhesion_distance = 0.0;     ///< d_adh [m], range of the adhesive tail outside contact
  double rolling_friction = 0.0;      ///< mu_r [-]; 0 switches rolling resistance off

  bool has_adhesion() const { return surface_energy > 0.0; }
  bool has_rolling() const { return rolling_friction > 0.0; }
};

/// beta of the damping coefficient d_N = beta sqrt(k_N m_eff), from the restitution coefficient e:
/// beta = 2 |ln e| / sqrt(ln(e)^2 + pi^2), and beta = 2 (critical damping) for e = 0 (MODEL.md section 2).
inline double damping_factor_from_restitution(double e) {
  PDAMP_REQUIRE(e >= 0.0 && e <= 1.0, "restitution {} outside [0, 1]", e);
  if (e == 0.0) return 2.0;
  const double l = std::log(e);
  return 2.0 * std::abs(l) / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

/// k_T = (1 - nu) / (1 - nu/2) k_N (MODEL.md section 2).
inline double tangential_stiffness_from_poisson(double k_n, double nu) { return (1.0 - nu) / (1.0 - 0.5 * nu) * k_n; }

/// The penalty stiffness rule of MODEL.md section 2:
/// k_N = max( 8 pi rho V_max^2 r_max / c_g^2 , 4 pi gamma / c_g ).
inline double stiffness_from_penetration_rule(double c_g, double v_max, double r_max, double density,
                                              double surface_energy) {
  const double pi = std::numbers::pi;
  return std::max(8.0 * pi * density * v_max * v_max * r_max / (c_g * c_g), 4.0 * pi * surface_energy / c_g);
}

/// Pull-off force of DMT adhesion, F_po = 4 pi gamma r_eff [N].
inline double pull_off_force(double surface_energy, double r_eff) {
  return 4.0 * std::numbers::pi * surface_energy * r_eff;
}

/// Geometry and kinematics of one contact, from particle i's point of view.
struct ContactGeometry {
  Vec3 normal;         ///< n, unit vector from i towards j (or towards the wall)
  double gap;          ///< g_N = |x_j - x_i| - (r_i + r_j) [m]; contact while g_N <= 0
  Vec3 relative_velocity;  ///< v_rel of i's material point relative to j's at the contact point [m/s]
  Vec3 relative_spin;      ///< omega_i - omega_j [rad/s] (walls: omega_i)
  double lever_i;      ///< r_i + g_N/2, distance from i's centre to the contact point [m]
  double lever_j;      ///< r_j + g_N/2 [m] (walls: g_N/2)
  double effective_mass;    ///< m_eff [kg]
  double effective_radius;  ///< r_eff [m]
};

/// The history of one contact: tangential gap, rolling angle, and whether the pair is adhesively engaged
/// (has touched and not yet snapped off).
struct ContactHistory {
  Vec3 tangential;          ///< g_T [m]
  Vec3 rolling;             ///< rolling angle history [rad]
  double repulsion = 0.0;   ///< P = |f_CN| at the last evaluation [N], for the energy ledger's trapezoid rule
  double gap = 0.0;         ///< g_N at the last evaluation [m]
  std::uint8_t engaged = 0;   ///< adhesion: has touched and not yet snapped off
  std::uint8_t touching = 0;  ///< g_N <= 0 at the last evaluation (its spring may hold energy in the cut-off)
};

/// What one contact does to its two bodies during a step. The ledger derives the normal and frictional
/// dissipation from the work of these forces (book_contact_energy); the rolling share and the adhesion
/// hysteresis are reported here.
struct ContactResult {
  Vec3 force_on_i;  ///< total force on i; j receives the opposite
  Vec3 torque_on_i;
  Vec3 torque_on_j;
  double dissipated_rolling = 0.0;   ///< rolling resistance, from its power balance [J]
  double dissipated_adhesion = 0.0;  ///< adhesion hysteresis, F_po d_adh / 2 at snap-off [J]
};

/// Projects a stored history vector onto the plane normal to n and rescales it to its previous length, as
/// established DEM codes do when the contact frame rotates (MODEL.md section 2).
inline Vec3 rotate_history_into_plane(const Vec3& history, const Vec3& n) {
  const double length2 = norm2(history);
  if (length2 == 0.0) return history;
  Vec3 projected = history - dot(history, n) * n;
  const double projected2 = norm2(projected);
  if (projected2 == 0.0) return Vec3{};
  return std::sqrt(length2 / projected2) * projected;
}

/// A spring-dashpot on a history vector, limited by a Coulomb bound (the tangential and the rolling law share
/// it). Advances history by dt*rate while sticking; on slip resets it so that spring and dashpot together carry
/// exactly the bound. Returns the generalised force and adds the energy it dissipated during the step.
inline Vec3 coulomb_spring_dashpot(Vec3& history, const Vec3& rate, double stiffness, double damping, double bound,
                                   double dt, double& dissipated) {
  const double stored_before = 0.5 * stiffness * norm2(history);
  history += dt * rate;
  Vec3 force = -(stiffness * history + damping * rate);
  const double magnitude2 = norm2(force);
  if (magnitude2 > bound * bound) {
    force *= bound / std::sqrt(magnitude2);
    history = -(1.0 / stiffness) * (force + damping * rate);
  }
  // Work balance: what the force took out of the bodies, less what the spring now stores.
  dissipated += -dt * dot(force, rate) - (0.5 * stiffness * norm2(history) - stored_before);
  return force;
}

/// Evaluates one contact (MODEL.md section 2) and advances its history by one step dt.
///
///   f_CN = min(0, k_N g_N + d_N dg_N/dt) n                         (normal, tension cut-off)
///   f_CT = -(k_T g_T + d_T v_T), |f_CT| <= mu |f_CN|               (tangential, history g_T)
///   f_AN = F_po n in contact, F_po (1 - g_N/d_adh) n for 0 < g_N < d_adh, if the pair is engaged
///   m_R  = -(k_R theta_R + d_R omega_R), |m_R| <= mu_r r_eff |f_CN|  (rolling, optional)
///
/// Adhesion has hysteresis: a pair feels the adhesive tail only after it has touched, and snaps off at
/// g_N = d_adh, which dissipates F_po d_adh / 2 per contact. Rolling resistance uses k_R = k_T r_eff^2 and
/// d_R = d_T r_eff^2 on omega_R, the tangential part of omega_i - omega_j. Units: SI.
template <bool kAdhesion, bool kRolling>
inline ContactResult evaluate_contact(const ContactGeometry& geo, const ContactLaw& law, ContactHistory& history,
                                      double dt) {
  ContactResult result;
  const Vec3& n = geo.normal;
  const double g = geo.gap;
  history.gap = g;
  if (g > 0.0) {
    history.repulsion = 0.0;
    history.touching = 0;
    history.tangential = Vec3{};
    if constexpr (kRolling) history.rolling = Vec3{};
    if constexpr (kAdhesion) {
      if (history.engaged) {
        const double f_po = pull_off_force(law.surface_energy, geo.effective_radius);
        if (g < law.adhesion_distance) {
          result.force_on_i = f_po * (1.0 - g / law.adhesion_distance) * n;
        } else {
          history.engaged = 0;
          result.dissipated_adhesion = 0.5 * f_po * law.adhesion_distance;
        }
      }
    }
    return result;
  }

  // Normal: the repulsive magnitude is P = -min(0, k g + d gdot) >= 0, and gdot = -v_rel . n.
  const double v_n = dot(geo.relative_velocity, n);
  const double gap_rate = -v_n;
  const double damping = law.damping_factor * std::sqrt(law.normal_stiffness * geo.effective_mass);
  const double spring_dashpot = law.normal_stiffness * g + damping * gap_rate;
  const double repulsion = spring_dashpot < 0.0 ? -spring_dashpot : 0.0;
  history.repulsion = repulsion;
  history.touching = 1;
  Vec3 force = -repulsion * n;

  // Tangential: the history is rotated into the current tangent plane, then advanced.
  const Vec3 v_t = geo.relative_velocity - v_n * n;
  history.tangential = rotate_history_into_plane(history.tangential, n);
  double friction_estimate = 0.0;  // the ledger measures friction from the work instead
  const Vec3 f_t = coulomb_spring_dashpot(history.tangential, v_t, law.tangential_stiffness, damping,
                                          law.friction * repulsion, dt, friction_estimate);
  force += f_t;
  const Vec3 arm_torque = cross(n, f_t);
  result.torque_on_i = geo.lever_i * arm_torque;
  result.torque_on_j = geo.lever_j * arm_torque;

  if constexpr (kRolling) {
    const double r2 = geo.effective_radius * geo.effective_radius;
    const Vec3 spin_t = geo.relative_spin - dot(geo.relative_spin, n) * n;
    history.rolling = rotate_history_into_plane(history.rolling, n);
    const Vec3 m_r = coulomb_spring_dashpot(history.rolling, spin_t, law.tangential_stiffness * r2, damping * r2,
                                            law.rolling_friction * geo.effective_radius * repulsion, dt,
                                            result.dissipated_rolling);
    result.torque_on_i += m_r;
    result.torque_on_j -= m_r;
  }

  if constexpr (kAdhesion) {
    history.engaged = 1;
    force += pull_off_force(law.surface_energy, geo.effective_radius) * n;
  }
  result.force_on_i = force;
  return result;
}

/// Energy held by a contact: springs and the adhesion potential. The adhesion potential of an engaged pair is
/// U = F_po g_N in contact and F_po (g_N - g_N^2 / (2 d_adh)) in the tail, so U = 0 at first touch and
/// F_po d_adh / 2 at snap-off, where it is booked as dissipated.
struct ContactEnergy {
  double normal_spring = 0.0;
  double tangential_spring = 0.0;
  double rolling_spring = 0.0;
  double adhesion = 0.0;
};

inline ContactEnergy contact_energy(double gap, double effective_radius, const ContactLaw& law,
                                    const ContactHistory& history) {
  // An apart pair keeps no spring energy even if its history has not been cleared yet.
  ContactEnergy energy;
  if (gap <= 0.0) {
    energy.normal_spring = 0.5 * law.normal_stiffness * gap * gap;
    energy.tangential_spring = 0.5 * law.tangential_stiffness * norm2(history.tangential);
    energy.rolling_spring =
        0.5 * law.tangential_stiffness * effective_radius * effective_radius * norm2(history.rolling);
  }
  if (law.has_adhesion() && history.engaged) {
    const double f_po = pull_off_force(law.surface_energy, effective_radius);
    const double g = std::min(gap, law.adhesion_distance);
    energy.adhesion = g <= 0.0 ? f_po * g : f_po * (g - 0.5 * g * g / law.adhesion_distance);
  }
  return energy;
}

}  // namespace pdamp::dem

namespace pdamp::dem {

inline double stored_energy(double gap, double effective_radius, const ContactLaw& law,
                            const ContactHistory& history) {
  const ContactEnergy e = contact_energy(gap, effective_radius, law, history);
  return e.normal_spring + e.tangential_spring + e.rolling_spring + e.adhesion;
}

/// Dissipation of one contact over one step, split for the ledger.
struct ContactDissipation {
  double normal = 0.0;
  double friction = 0.0;
  double rolling = 0.0;
  double adhesion = 0.0;
};

/// The energy one contact dissipated during a step, from its work balance. Velocity Verlet changes the kinetic
/// energy by exactly the trapezoid work (F_n + F_{n+1})/2 . dx (plus a bounded term that telescopes), so
///   dissipated = -work - (stored_{n+1} - stored_n),
/// with `work` that trapezoid work of the contact on its two bodies (relative to a moving wall), makes the ledger
/// close to round-off and O(dt^2) boundary terms rather than drifting. The normal share is the same trapezoid
/// along the gap for the normal law alone, -(P_n + P_{n+1})/2 (g_{n+1} - g_n) - (E_N,n+1 - E_N,n); rolling and
/// adhesion come from the kernel; friction (tangential dashpot plus sliding) is the rest.
inline ContactDissipation contact_dissipation(const ContactLaw& law, double effective_radius,
                                              const ContactHistory& before, double gap_before,
                                              const ContactHistory& after, double work, const ContactResult& result) {
  const double gap_after = after.gap;
  ContactDissipation d;
  const double total = -work - (stored_energy(gap_after, effective_radius, law, after) -
                                stored_energy(gap_before, effective_radius, law, before));
  const double overlap_before = std::min(gap_before, 0.0), overlap_after = std::min(gap_after, 0.0);
  d.normal = -0.5 * (before.repulsion + after.repulsion) * (gap_after - gap_before) -
             0.5 * law.normal_stiffness * (overlap_after * overlap_after - overlap_before * overlap_before);
  d.rolling = result.dissipated_rolling;
  d.adhesion = result.dissipated_adhesion;
  d.friction = total - d.normal - d.rolling - d.adhesion;
  return d;
}

}  // namespace pdamp::dem
