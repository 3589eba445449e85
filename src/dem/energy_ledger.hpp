#pragma once
#include <vector>
// The energy ledger of the powder: every term of the balance
//   (initial total + work of moving walls) = (current total + dissipated)
// so that the closure, their difference, measures the integration error.

namespace pdamp::dem {

struct EnergyLedger {
  // State terms at the current step [J].
  double kinetic_translational = 0.0;  ///< free particles only; driven ones count as boundaries
  double kinetic_rotational = 0.0;
  double gravitational = 0.0;  ///< -sum m_i g . x_i
  double normal_spring = 0.0;
  double tangential_spring = 0.0;
  double rolling_spring = 0.0;
  double adhesion = 0.0;  ///< potential of engaged adhesive pairs (contact_energy)
  // Accumulated since the start [J].
  double wall_work = 0.0;  ///< work done on the particles by moving walls and driven (kinematic) particles
  double dissipated_normal = 0.0;
  double dissipated_friction = 0.0;
  double dissipated_rolling = 0.0;
  double dissipated_adhesion = 0.0;
  double initial_total = 0.0;

  double current_total() const {
    return kinetic_translational + kinetic_rotational + gravitational + normal_spring + tangential_spring +
           rolling_spring + adhesion;
  }
  double dissipated_total() const {
    return dissipated_normal + dissipated_friction + dissipated_rolling + dissipated_adhesion;
  }
  /// (initial + wall work) - (current + dissipated): zero for exact integration.
  double closure() const { return (initial_total + wall_work) - (current_total() + dissipated_total()); }

  /// Every term but the initial total, in declaration order (a reduction over ranks sums them at once).
  std::vector<double*> terms() {
    return {&kinetic_translational, &kinetic_rotational,  &gravitational,      &normal_spring,
            &tangential_spring,     &rolling_spring,      &adhesion,           &wall_work,
            &dissipated_normal,     &dissipated_friction, &dissipated_rolling, &dissipated_adhesion};
  }
  /// Adds the accumulated terms (wall work, dissipation) of `other`.
  void add_accumulated(const EnergyLedger& other) {
    wall_work += other.wall_work;
    dissipated_normal += other.dissipated_normal;
    dissipated_friction += other.dissipated_friction;
    dissipated_rolling += other.dissipated_rolling;
    dissipated_adhesion += other.dissipated_adhesion;
  }
};

}  // namespace pdamp::dem
