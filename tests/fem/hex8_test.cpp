// Hex8 element: patch test, tangent vs finite differences, SVK stress, mass, optimised vs reference.
#include "fem/hex8.hpp"
#include "fem/material.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace pdamp::fem {
namespace {

Hex8Coords unit_cube(double h = 1.0) {
  Hex8Coords X;
  for (int a = 0; a < 8; ++a)
    X[a] = {0.5 * h * (1 + hex8_corner[a][0]), 0.5 * h * (1 + hex8_corner[a][1]),
            0.5 * h * (1 + hex8_corner[a][2])};
  return X;
}

/// A distorted, non-parallelepiped hex (every node moved), still well-shaped.
Hex8Coords distorted_hex() {
  Hex8Coords X = unit_cube(2.0e-3);
  const double shift[8][3] = {{0.1, 0.05, -0.08},  {0.02, -0.1, 0.07}, {-0.06, 0.09, 0.03},
                              {0.08, -0.04, -0.1}, {-0.03, 0.07, 0.1}, {0.09, 0.02, -0.05},
                              {-0.1, -0.06, 0.04}, {0.05, 0.1, -0.02}};
  for (int a = 0; a < 8; ++a)
    for (int i = 0; i < 3; ++i) X[a][i] += 2.0e-3 * 0.3 * shift[a][i];
  return X;
}

Hex8Vector finite_deformation(const Hex8Coords& X) {
  // Rotation of 0.4 rad about an oblique axis plus a 5 % stretch and shear: strains and rotations far
  // beyond the linear range, so the geometric stiffness matters.
  const double c = std::cos(0.4), s = std::sin(0.4);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  Eigen::Matrix3d U;
  U << 1.05, 0.03, 0.0, 0.03, 0.98, 0.02, 0.0, 0.02, 1.04;
  const Eigen::Matrix3d F = R * U;
  Hex8Vector u;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-1.0, 1.0);
  for (int a = 0; a < 8; ++a) {
    const Eigen::Vector3d x0(X[a].x, X[a].y, X[a].z);
    const Eigen::Vector3d x = F * x0;
    for (int i = 0; i < 3; ++i) u[3 * a + i] = x[i] - x0[i] + 1e-5 * noise(rng);
  }
  return u;
}

const SvkMaterial steel{8000.0, 175.0e9, 0.27};

TEST(Hex8, TangentEqualsFiniteDifferenceOfInternalForce) {
  const Hex8Coords X = distorted_hex();
  const Hex8Geometry g = hex8_geometry(X);
  const Hex8Vector u = finite_deformation(X);
  Hex8Vector f;
  Hex8Matrix K;
  hex8_internal_force(g, steel.lame_lambda(), steel.lame_mu(), u, f, &K, nullptr);
  // Central differences, step 1e-7 of the element size: truncation O(eps^2) ~ 1e-14 relative.
  const double eps = 2.0e-3 * 1e-6;
  Hex8Matrix K_fd;
  for (int c = 0; c < 24; ++c) {
    Hex8Vector up = u, um = u, fp, fm;
    up[c] += eps;
    um[c] -= eps;
    hex8_internal_force(g, steel.lame_lambda(), steel.lame_mu(), up, fp, nullptr, nullptr);
    hex8_internal_force(g, steel.lame_lambda(), steel.lame_mu(), um, fm, nullptr, nullptr);
    K_fd.col(c) = (fp - fm) / (2 * eps);
  }
  EXPECT_LT((K - K_fd).norm() / K.norm(), 1e-6);
  EXPECT_LT((K - K.transpose()).norm() / K.norm(), 1e-12);
}

TEST(Hex8, OptimisedKernelsAgreeWithReference) {
  const Hex8Coords X = distorted_hex();
  const Hex8Geometry g = hex8_geometry(X);
  const Hex8Vector u = finite_deformation(X);
  const Hex8Result ref = hex8_internal_force_reference(X, steel, u);
  Hex8Vector f;
  Hex8Matrix K;
  double energy = 0.0;
  hex8_internal_force(g, steel.lame_lambda(), steel.lame_mu(), u, f, &K, &energy);
  EXPECT_LT((f - ref.force).norm() / ref.force.norm(), 1e-13);
  EXPECT_LT((K - ref.tangent).norm() / ref.tangent.norm(), 1e-13);
  EXPECT_NEAR(energy, ref.strain_energy, 1e-13 * ref.strain_energy);

  // Batch kernel: the element in lanes 0 and 5 with different displacements, other lanes empty.
  Hex8GeometryBatch batch{};
  set_lane(batch, 0, g);
  set_lane(batch, 5, g);
  Hex8BatchData data{};
  const Hex8Vector u5 = 0.5 * u;
  for (int a = 0; a < 8; ++a)
    for (int i = 0; i < 3; ++i) data.u[a][i][0] = u[3 * a + i], data.u[a][i][5] = u5[3 * a + i];
  hex8_internal_force_batch(batch, steel.lame_lambda(), steel.lame_mu(), data);
  const Hex8Result ref5 = hex8_internal_force_reference(X, steel, u5);
  double err0 = 0.0, err5 = 0.0, empty = 0.0;
  for (int a = 0; a < 8; ++a)
    for (int i = 0; i < 3; ++i) {
      err0 = std::max(err0, std::abs(data.force[a][i][0] - ref.force[3 * a + i]));
      err5 = std::max(err5, std::abs(data.force[a][i][5] - ref5.force[3 * a + i]));
      empty = std::max(empty, std::abs(data.force[a][i][3]));
    }
  EXPECT_LT(err0, 1e-13 * ref.force.lpNorm<Eigen::Infinity>());
  EXPECT_LT(err5, 1e-13 * ref5.force.lpNorm<Eigen::Infinity>());
  EXPECT_EQ(empty, 0.0);
  EXPECT_NEAR(data.strain_energy[0], ref.strain_energy, 1e-13 * ref.strain_energy);
  EXPECT_NEAR(data.strain_energy[5], ref5.strain_energy, 1e-13 * ref5.strain_energy);
}

TEST(Hex8, SvkStressOfHomogeneousStretchMatchesHandFormula) {
  // u = (s-1) x e_x on a unit cube: F = diag(s, 1, 1), E_11 = (s^2 - 1)/2, others 0;
  // S_11 = (lambda + 2 mu) E_11, S_22 = S_33 = lambda E_11, P_11 = s S_11.
  const double s = 1.1;
  const Hex8Coords X = unit_cube(1.0);
  Hex8Vector u = Hex8Vector::Zero();
  for (int a = 0; a < 8; ++a) u[3 * a] = (s - 1) * X[a].x;
  const double lambda = steel.lame_lambda(), mu = steel.lame_mu();
  const double E11 = 0.5 * (s * s - 1);
  Tensor3 H{};
  H[0][0] = s - 1;
  const Tensor3 S = svk_stress(green_lagrange_strain(H), lambda, mu);
  EXPECT_NEAR(S[0][0], (lambda + 2 * mu) * E11, 1e-12 * S[0][0]);
  EXPECT_NEAR(S[1][1], lambda * E11, 1e-12 * S[1][1]);
  EXPECT_EQ(S[0][1], 0.0);
  // Nodal force on the face x = 1: total P_11 * area = s S_11.
  Hex8Vector f;
  double energy = 0.0;
  hex8_internal_force(hex8_geometry(X), lambda, mu, u, f, nullptr, &energy);
  double fx_right = 0.0;
  for (int a = 0; a < 8; ++a)
    if (X[a].x > 0.5) fx_right += f[3 * a];
  EXPECT_NEAR(fx_right, s * (lambda + 2 * mu) * E11, 1e-9 * s * (lambda + 2 * mu) * E11);
  EXPECT_NEAR(energy, 0.5 * (lambda + 2 * mu) * E11 * E11, 1e-9 * energy);
  // Lame constants of steel: lambda = E nu/((1+nu)(1-2nu)), mu = E/(2(1+nu)).
  EXPECT_NEAR(lambda, 175e9 * 0.27 / (1.27 * 0.46), 1.0);
  EXPECT_NEAR(mu, 175e9 / 2.54, 1.0);
}

TEST(Hex8, ConsistentMassSumsToElementMass) {
  const Hex8Coords X = distorted_hex();
  const Hex8Geometry g = hex8_geometry(X);
  const Hex8ScalarMass m = hex8_scalar_mass(g, 8000.0);
  EXPECT_NEAR(m.sum(), 8000.0 * g.volume, 1e-12 * 8000.0 * g.volume);
  EXPECT_LT((m - m.transpose()).norm(), 1e-15 * m.norm());
  // For a cube, the consistent mass has the closed form rho V/216 * (2^(3-k)), k = differing coordinates.
  const Hex8ScalarMass mc = hex8_scalar_mass(hex8_geometry(unit_cube(1.0)), 1.0);
  EXPECT_NEAR(mc(0, 0), 8.0 / 216.0, 1e-15);
  EXPECT_NEAR(mc(0, 1), 4.0 / 216.0, 1e-15);
  EXPECT_NEAR(mc(0, 2), 2.0 / 216.0, 1e-15);
  EXPECT_NEAR(mc(0, 6), 1.0 / 216.0, 1e-15);
}

TEST(Quad4, PressureLoadSumsToPressureTimesArea) {
  std::array<Vec3, 4> X = {Vec3{0, 0, 0}, Vec3{0, 0.02, 0}, Vec3{0, 0.02, 0.132}, Vec3{0, 0, 0.132}};
  // Node order: normal = (X1-X0) x (X3-X0) = y x z = +x. Pressure 1e5 Pa pushes along -n = -x.
  const auto f = quad4_pressure_load(X, 1.0e5);
  Vec3 total;
  for (const Vec3& fa : f) total += fa;
  EXPECT_NEAR(total.x, -264.0, 1e-9);
  EXPECT_NEAR(total.y, 0.0, 1e-12);
  EXPECT_NEAR(quad4_area_vector(X).x, 0.02 * 0.132, 1e-15);
}

}  // namespace
}  // namespace pdamp::fem
