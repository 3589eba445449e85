#pragma once
// Saint Venant-Kirchhoff hyperelasticity (docs/model.md section 3): S = lambda tr(E) I + 2 mu E, with E the
// Green-Lagrange strain. Valid for large rotations, small strains (the beam's strains are ~1e-4).
#include "core/error.hpp"

#include <array>

namespace pdamp::fem {

/// Structural material: density [kg/m^3], Young's modulus [Pa], Poisson's ratio [-].
struct SvkMaterial {
  double density = 8000.0;
  double youngs_modulus = 175.0e9;
  double poisson_ratio = 0.27;

  /// Lame's first parameter lambda = E nu / ((1 + nu)(1 - 2 nu)) [Pa].
  double lame_lambda() const {
    return youngs_modulus * poisson_ratio / ((1.0 + poisson_ratio) * (1.0 - 2.0 * poisson_ratio));
  }
  /// Shear modulus mu = E / (2 (1 + nu)) [Pa].
  double lame_mu() const { return youngs_modulus / (2.0 * (1.0 + poisson_ratio)); }

  /// Always-on sanity check of the parameters; `where` names the config key for the message.
  void validate(const char* where = "material") const {
    PDAMP_REQUIRE(density > 0.0, "{}.density: {}, must be > 0", where, density);
    PDAMP_REQUIRE(youngs_modulus > 0.0, "{}.youngs_modulus: {}, must be > 0", where, youngs_modulus);
    PDAMP_REQUIRE(poisson_ratio > -1.0 && poisson_ratio < 0.5, "{}.poisson_ratio: {}, must be in (-1, 0.5)",
                  where, poisson_ratio);
  }
};

/// 3x3 tensor, row-major: t[i][j].
using Tensor3 = std::array<std::array<double, 3>, 3>;

/// Green-Lagrange strain E = (F^T F - I)/2 from the displacement gradient H = Grad u (F = I + H):
/// E = (H + H^T + H^T H)/2.
inline Tensor3 green_lagrange_strain(const Tensor3& H) {
  Tensor3 E{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double hth = 0.0;
      for (int k = 0; k < 3; ++k) hth += H[k][i] * H[k][j];
      E[i][j] = 0.5 * (H[i][j] + H[j][i] + hth);
    }
  }
  return E;
}

/// Second Piola-Kirchhoff stress of SVK: S = lambda tr(E) I + 2 mu E [Pa].
inline Tensor3 svk_stress(const Tensor3& E, double lambda, double mu) {
  const double tr = E[0][0] + E[1][1] + E[2][2];
  Tensor3 S{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) S[i][j] = 2.0 * mu * E[i][j] + (i == j ? lambda * tr : 0.0);
  }
  return S;
}

/// Strain energy density of SVK: W = lambda/2 tr(E)^2 + mu E:E = S:E / 2 [J/m^3].
inline double svk_energy_density(const Tensor3& E, double lambda, double mu) {
  const double tr = E[0][0] + E[1][1] + E[2][2];
  double ee = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) ee += E[i][j] * E[i][j];
  return 0.5 * lambda * tr * tr + mu * ee;
}

}  // namespace pdamp::fem
