#pragma once
// The powder's contact law (docs/model.md section 2): linear spring-dashpot in the normal direction with a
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
/// beta = 2 |ln e| / sqrt(ln(e)^2 + pi^2), and beta = 2 (critical damping) for e = 0 (docs/model.md section
/// 2).
inline double damping_factor_from_restitution(double e) {
  PDAMP_REQUIRE(e >= 0.0 && e <= 1.0, "restitution {} outside [0, 1]", e);
  if (e == 0.0) return 2.0;
  const double l = std::log(e);
  return 2.0 * std::abs(l) / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

/// d_N = beta sqrt(k_N m_eff) [N s/m] (docs/model.md section 2).
inline double normal_damping(const ContactLaw& law, double effective_mass) {
  return law.damping_factor * std::sqrt(law.normal_stiffness * effective_mass);
}

/// k_T = (1 - nu) / (1 - nu/2) k_N (docs/model.md section 2).
inline double tangential_stiffness_from_poisson(double k_n, double nu) {
  return (1.0 - nu) / (1.0 - 0.5 * nu) * k_n;
}

/// The penalty stiffness rule of docs/model.md section 2:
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
  Vec3 normal;             ///< n, unit vector from i towards j (or towards the wall)
  double gap;              ///< g_N = |x_j - x_i| - (r_i + r_j) [m]; contact while g_N <= 0
  Vec3 relative_velocity;  ///< v_rel of i's material point relative to j's at the contact point [m/s]
  Vec3 relative_spin;      ///< omega_i - omega_j [rad/s] (walls: omega_i)
  double lever_i;          ///< r_i + g_N/2, distance from i's centre to the contact point [m]
  double lever_j;          ///< r_j + g_N/2 [m] (walls: g_N/2)
  double damping;  ///< d_N = beta sqrt(k_N m_eff) [N s/m] (normal_damping()), with m_eff = m_i for walls
  double effective_radius;  ///< r_eff [m]
};

/// The history of one contact: tangential gap, the last forces (for the energy ledger's trapezoid rule), and
/// whether the pair touches or is adhesively engaged (has touched and not yet snapped off).
struct ContactHistory {
  Vec3 tangential;            ///< g_T [m]
  Vec3 tangential_force;      ///< f_CT at the last evaluation [N]
  double repulsion = 0.0;     ///< P = |f_CN| at the last evaluation [N]
  double gap = 0.0;           ///< g_N at the last evaluation [m]
  std::uint8_t engaged = 0;   ///< adhesion: has touched and not yet snapped off
  std::uint8_t touching = 0;  ///< g_N <= 0 at the last evaluation (its spring may hold energy in the cut-off)

  bool active() const { return (touching | engaged) != 0; }
};

/// The rolling-resistance history, kept only when rolling resistance is on.
struct RollingHistory {
  Vec3 angle;   ///< theta_R [rad]
  Vec3 torque;  ///< m_R at the last evaluation [N m]
};

/// Energy one contact dissipated during one step, split for the ledger [J].
struct ContactDissipation {
  double normal = 0.0;    ///< normal dashpot and tension cut-off
  double friction = 0.0;  ///< tangential dashpot plus sliding
  double rolling = 0.0;
  double adhesion = 0.0;  ///< adhesion hysteresis (mostly F_po d_adh / 2 at snap-off)
};

/// What one contact does to its two bodies during a step.
struct ContactResult {
  Vec3 force_on_i;  ///< total force on i; j receives the opposite
  Vec3 torque_on_i;
  Vec3 torque_on_j;
  ContactDissipation dissipated;  ///< filled when the ledger is counted
};

/// Projects a stored history vector onto the plane normal to n and rescales it to its previous length, as
/// established DEM codes do when the contact frame rotates (docs/model.md section 2).
inline Vec3 rotate_history_into_plane(const Vec3& history, const Vec3& n, double length2) {
  if (length2 == 0.0) return history;
  Vec3 projected = history - dot(history, n) * n;
  const double projected2 = norm2(projected);
  if (projected2 == 0.0) return Vec3{};
  return std::sqrt(length2 / projected2) * projected;
}
inline Vec3 rotate_history_into_plane(const Vec3& history, const Vec3& n) {
  return rotate_history_into_plane(history, n, norm2(history));
}

/// A spring-dashpot on a history vector, limited by a Coulomb bound (the tangential and the rolling law share
/// it). Advances the history by dt*rate while sticking; on slip resets it so that spring and dashpot together
/// carry exactly the bound: history = -(force + damping*rate)/stiffness. Returns the generalised force.
inline Vec3 coulomb_spring_dashpot(Vec3& history, const Vec3& rate, double stiffness, double damping,
                                   double bound, double dt) {
  history += dt * rate;
  Vec3 force = -(stiffness * history + damping * rate);
  const double magnitude2 = norm2(force);
  if (magnitude2 > bound * bound) {
    force *= bound / std::sqrt(magnitude2);
    history = -(1.0 / stiffness) * (force + damping * rate);
  }
  return force;
}

/// Magnitude A of the adhesive attraction and the adhesion potential U of a pair with gap g (docs/model.md
/// section 2, regularised DMT): A = F_po in contact and F_po (1 - g/d_adh) in the tail; U = F_po g in contact
/// and F_po (g - g^2 / (2 d_adh)) in the tail, so U = 0 at first touch and F_po d_adh / 2 at snap-off. Both
/// are zero for a pair that is not engaged.
struct Adhesion {
  double attraction = 0.0;
  double potential = 0.0;
};
inline Adhesion adhesion_state(double gap, bool engaged, double pull_off, double distance) {
  if (!engaged || pull_off == 0.0) return {};
  if (gap <= 0.0) return {pull_off, pull_off * gap};
  const double g = std::min(gap, distance);
  return {pull_off * (1.0 - g / distance), pull_off * (g - 0.5 * g * g / distance)};
}

/// Evaluates one contact (docs/model.md section 2) and advances its history by one step dt.
///
///   f_CN = min(0, k_N g_N + d_N dg_N/dt) n                         (normal, tension cut-off)
///   f_CT = -(k_T g_T + d_T v_T), |f_CT| <= mu |f_CN|               (tangential, history g_T)
///   f_AN = A n, A = F_po in contact, F_po (1 - g_N/d_adh) for 0 < g_N < d_adh, once the pair is engaged
///   m_R  = -(k_R theta_R + d_R omega_R), |m_R| <= mu_r r_eff |f_CN|  (rolling, optional)
///
/// Adhesion has hysteresis: a pair feels the adhesive tail only after it has touched, and snaps off at
/// g_N = d_adh, which dissipates F_po d_adh / 2 per contact. Rolling resistance uses k_R = k_T r_eff^2 and
/// d_R = d_T r_eff^2 on omega_R, the tangential part of omega_i - omega_j. Units: SI.
///
/// Energy (kLedger): velocity Verlet changes the kinetic energy by the trapezoid work (F_n + F_{n+1})/2 . dx
/// of each force (plus a bounded term that telescopes), so each law's dissipation over the step is its
/// trapezoid work less the change of what it stores, e.g. for the normal law
///   -(P_n + P_{n+1})/2 (g_{n+1} - g_n) - k_N/2 (min(g_{n+1},0)^2 - min(g_n,0)^2),
/// and likewise for friction (f_CT on dt v_T), rolling (m_R on dt omega_R) and adhesion (A along g_N). The
/// ledger then closes to round-off and O(dt^2) boundary terms instead of drifting. `gap_before` is g_N at the
/// previous step (the history's own value when the contact was active).
template <bool kAdhesion, bool kRolling, bool kLedger>
inline ContactResult evaluate_contact(const ContactGeometry& geo, const ContactLaw& law,
                                      ContactHistory& history, RollingHistory* rolling, double gap_before,
                                      double dt) {
  ContactResult result;
  const Vec3& n = geo.normal;
  const double g = geo.gap;
  const double k_n = law.normal_stiffness;
  // The state before the step, for the ledger.
  const double repulsion_before = history.repulsion;
  const double overlap_before = std::min(gap_before, 0.0);
  const Vec3 tangential_force_before = history.tangential_force;
  const double tangential_stored_before = norm2(history.tangential);
  const bool engaged_before = history.engaged != 0;
  double pull_off = 0.0;
  if constexpr (kAdhesion) pull_off = pull_off_force(law.surface_energy, geo.effective_radius);

  RollingHistory rolling_before;
  if constexpr (kRolling) rolling_before = *rolling;
  const double r2 = geo.effective_radius * geo.effective_radius;
  const double k_r = law.tangential_stiffness * r2;

  history.gap = g;
  const double v_n = dot(geo.relative_velocity, n);
  const Vec3 v_t = geo.relative_velocity - v_n * n;
  Vec3 spin_t;
  if constexpr (kRolling) spin_t = geo.relative_spin - dot(geo.relative_spin, n) * n;
  double repulsion = 0.0;
  if (g > 0.0) {
    history.repulsion = 0.0;
    history.touching = 0;
    history.tangential = Vec3{};
    history.tangential_force = Vec3{};
    if constexpr (kRolling) *rolling = RollingHistory{};
    if constexpr (kAdhesion) {
      if (history.engaged && g >= law.adhesion_distance) history.engaged = 0;
    }
  } else {
    // Normal: the repulsive magnitude is P = -min(0, k g + d gdot) >= 0, and gdot = -v_rel . n.
    const double damping = geo.damping;
    const double spring_dashpot = k_n * g - damping * v_n;
    repulsion = spring_dashpot < 0.0 ? -spring_dashpot : 0.0;
    history.repulsion = repulsion;
    history.touching = 1;
    result.force_on_i = -repulsion * n;

    // Tangential: the history is rotated into the current tangent plane, then advanced.
    history.tangential = rotate_history_into_plane(history.tangential, n, tangential_stored_before);
    const Vec3 f_t = coulomb_spring_dashpot(history.tangential, v_t, law.tangential_stiffness, damping,
                                            law.friction * repulsion, dt);
    history.tangential_force = f_t;
    result.force_on_i += f_t;
    const Vec3 arm_torque = cross(n, f_t);
    result.torque_on_i = geo.lever_i * arm_torque;
    result.torque_on_j = geo.lever_j * arm_torque;

    if constexpr (kRolling) {
      rolling->angle = rotate_history_into_plane(rolling->angle, n);
      const Vec3 m_r = coulomb_spring_dashpot(rolling->angle, spin_t, k_r, damping * r2,
                                              law.rolling_friction * geo.effective_radius * repulsion, dt);
      rolling->torque = m_r;
      result.torque_on_i += m_r;
      result.torque_on_j -= m_r;
    }
    if constexpr (kAdhesion) history.engaged = 1;
  }
  Adhesion adhesion_after;
  if constexpr (kAdhesion) {
    adhesion_after = adhesion_state(g, history.engaged != 0, pull_off, law.adhesion_distance);
    result.force_on_i += adhesion_after.attraction * n;
  }

  if constexpr (kLedger) {
    const double overlap = std::min(g, 0.0);
    result.dissipated.normal = -0.5 * (repulsion_before + repulsion) * (g - gap_before) -
                               0.5 * k_n * (overlap * overlap - overlap_before * overlap_before);
    result.dissipated.friction =
        -0.5 * dt * dot(tangential_force_before + history.tangential_force, geo.relative_velocity) -
        0.5 * law.tangential_stiffness * (norm2(history.tangential) - tangential_stored_before);
    if constexpr (kRolling) {
      result.dissipated.rolling =
          -0.5 * dt * dot(rolling_before.torque + rolling->torque, geo.relative_spin) -
          0.5 * k_r * (norm2(rolling->angle) - norm2(rolling_before.angle));
    }
    if constexpr (kAdhesion) {
      const Adhesion before = adhesion_state(gap_before, engaged_before, pull_off, law.adhesion_distance);
      result.dissipated.adhesion = 0.5 * (before.attraction + adhesion_after.attraction) * (g - gap_before) -
                                   (adhesion_after.potential - before.potential);
    }
  }
  return result;
}

/// Force on i that a contact exerted at the previous evaluation, rebuilt from its history (normal n of now,
/// gap_before): the start value of the trapezoid work of moving boundaries.
inline Vec3 force_before_step(const ContactHistory& before, const Vec3& n, double gap_before,
                              const ContactLaw& law, double effective_radius) {
  const double attraction =
      adhesion_state(gap_before, before.engaged != 0, pull_off_force(law.surface_energy, effective_radius),
                     law.adhesion_distance)
          .attraction;
  return (attraction - before.repulsion) * n + before.tangential_force;
}

/// Energy held by a contact: springs and the adhesion potential.
struct ContactEnergy {
  double normal_spring = 0.0;
  double tangential_spring = 0.0;
  double rolling_spring = 0.0;
  double adhesion = 0.0;
};

inline ContactEnergy contact_energy(double gap, double effective_radius, const ContactLaw& law,
                                    const ContactHistory& history, const RollingHistory* rolling) {
  ContactEnergy energy;
  // An apart pair keeps no spring energy even if its history has not been cleared yet.
  if (gap <= 0.0) {
    energy.normal_spring = 0.5 * law.normal_stiffness * gap * gap;
    energy.tangential_spring = 0.5 * law.tangential_stiffness * norm2(history.tangential);
    if (rolling != nullptr) {
      energy.rolling_spring =
          0.5 * law.tangential_stiffness * effective_radius * effective_radius * norm2(rolling->angle);
    }
  }
  if (law.has_adhesion()) {
    energy.adhesion =
        adhesion_state(gap, history.engaged != 0, pull_off_force(law.surface_energy, effective_radius),
                       law.adhesion_distance)
            .potential;
  }
  return energy;
}

}  // namespace pdamp::dem
