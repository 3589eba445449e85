#pragma once
// Boundary conditions and loads of the structure (docs/model.md sections 3 and 5), as plain parameter
// structs the io module fills from the configuration.
#include "core/error.hpp"
#include "core/vec3.hpp"

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace pdamp::fem {

/// Piecewise-linear load factor f(t) through the points (t_k, f_k), t_k non-decreasing. Constant
/// extrapolation before the first and after the last point. Two points with the same time make a
/// jump; at the jump time itself the later point's value applies (right limit).
struct TimeCurve {
  std::vector<std::pair<double, double>> points{{0.0, 1.0}};

  double operator()(double t) const;
  void validate(const char* where = "curve") const;
  static TimeCurve constant(double factor) { return TimeCurve{{{0.0, factor}}}; }
};

/// The excitation of docs/model.md section 5: ramp 0 -> 1 over 5 ms, hold to 6 ms, drop to 0 at 6 ms.
inline TimeCurve paper_excitation_curve() {
  return TimeCurve{{{0.0, 0.0}, {5.0e-3, 1.0}, {6.0e-3, 1.0}, {6.0e-3, 0.0}}};
}

/// Uniform area load on a face set, a dead load on the reference configuration (prescribed first
/// Piola-Kirchhoff traction): t(t) = curve(t) (traction - pressure n), n the solid's outward normal.
/// A positive pressure pushes into the solid (on face x = 0, along +x).
struct SurfaceLoad {
  std::string face_set;
  double pressure = 0.0;  ///< Pa, along -n
  Vec3 traction{};        ///< Pa, fixed direction
  TimeCurve curve;
};

/// Zero displacement of the chosen components on a node set (the clamp).
struct DirichletCondition {
  std::string node_set = "clamp";
  std::array<bool, 3> fixed{true, true, true};
};

/// Rayleigh damping C = mass M + stiffness K_0 (K_0 the tangent of the undeformed structure); off by
/// default so that all dissipation is the powder's.
struct RayleighDamping {
  double mass = 0.0;       ///< 1/s
  double stiffness = 0.0;  ///< s
  bool enabled() const { return mass != 0.0 || stiffness != 0.0; }
};

}  // namespace pdamp::fem
