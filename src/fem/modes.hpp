#pragma once
// Natural frequencies of the undeformed structure: K_0 phi = omega^2 M phi on the free DOFs, K_0 the
// tangent at d = 0 (the linear stiffness), M the consistent mass. Spectra's SymGEigsShiftSolver in
// shift-invert mode with the CHOLMOD factor of K_0 - sigma M as the operator.
#include "fem/structure.hpp"

#include <vector>

namespace pdamp::fem {

struct ModesParams {
  int n_modes = 6;
  /// Shift sigma [rad^2/s^2]: 0 for a supported structure; negative (e.g. -1e4) for a free one, whose
  /// K_0 is singular.
  double shift = 0.0;
  int n_lanczos_vectors = 0;  ///< Spectra's ncv; 0 = max(2 n_modes + 1, 20), capped by the DOF count
  double tolerance = 1e-10;
  int max_iterations = 1000;
  bool with_shapes = false;
  /// Mass added on the diagonal, per full DOF [kg] (powder carried as a rigid mass); empty: none.
  std::vector<double> added_mass;
};

struct ModesResult {
  std::vector<double> frequencies_hz;  ///< ascending, omega / (2 pi)
  std::vector<double> eigenvalues;     ///< omega^2 [rad^2/s^2]
  /// Mass-normalised mode shapes (full-size, node-major), if requested.
  std::vector<std::vector<double>> shapes;
};

/// The n_modes lowest natural frequencies; throws pdamp::Error if Spectra does not converge.
ModesResult natural_frequencies(const StructuralModel& model, const ModesParams& params);

/// The lowest natural frequency of the undeformed structure [Hz] (one mode, to 1e-8); NaN when it cannot be
/// computed (a structure without supports has a singular stiffness: its lowest modes are rigid motions).
double first_natural_frequency(const StructuralModel& model);

/// Steps of dt per period of the lowest mode below which a run warns (docs/fem.md, "Unresolved modes").
inline constexpr double kMinStepsPerFirstPeriod = 20.0;

}  // namespace pdamp::fem
