#include "fem/hex8.hpp"

#include "core/error.hpp"

#include <Eigen/Dense>

#include <cmath>

namespace pdamp::fem {

namespace {

using Mat3 = Eigen::Matrix3d;

Mat3 jacobian(const Hex8Coords& X, const Hex8ShapeValues& s) {
  // J_{ij} = dX_i / dxi_j
  Mat3 J = Mat3::Zero();
  for (int a = 0; a < 8; ++a)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) J(i, j) += X[a][i] * s.dN_dxi[a][j];
  return J;
}

}  // namespace

Hex8ShapeValues hex8_shape(double xi, double eta, double zeta) {
  Hex8ShapeValues s{};
  for (int a = 0; a < 8; ++a) {
    const double px = 1.0 + xi * hex8_corner[a][0];
    const double py = 1.0 + eta * hex8_corner[a][1];
    const double pz = 1.0 + zeta * hex8_corner[a][2];
    s.N[a] = 0.125 * px * py * pz;
    s.dN_dxi[a][0] = 0.125 * hex8_corner[a][0] * py * pz;
    s.dN_dxi[a][1] = 0.125 * px * hex8_corner[a][1] * pz;
    s.dN_dxi[a][2] = 0.125 * px * py * hex8_corner[a][2];
  }
  return s;
}

std::array<double, 3> hex8_gauss_point(int g) {
  const double c = 1.0 / std::sqrt(3.0);
  // Same sign pattern as the corners, so Gauss point g is the one nearest node g.
  return {c * hex8_corner[g][0], c * hex8_corner[g][1], c * hex8_corner[g][2]};
}

double hex8_jacobian_determinant(const Hex8Coords& X, double xi, double eta, double zeta) {
  return jacobian(X, hex8_shape(xi, eta, zeta)).determinant();
}

double hex8_min_scaled_jacobian(const Hex8Coords& X, int* worst_point, bool include_corners) {
  double dets[16];
  double volume = 0.0;
  for (int g = 0; g < 8; ++g) {
    const auto p = hex8_gauss_point(g);
    dets[g] = hex8_jacobian_determinant(X, p[0], p[1], p[2]);
    volume += dets[g];
    dets[8 + g] = hex8_jacobian_determinant(X, hex8_corner[g][0], hex8_corner[g][1], hex8_corner[g][2]);
  }
  const double mean = std::abs(volume) / 8.0;
  int worst = 0;
  for (int p = 1; p < (include_corners ? 16 : 8); ++p)
    if (dets[p] < dets[worst]) worst = p;
  if (worst_point) *worst_point = worst;
  if (mean == 0.0) return dets[worst] < 0.0 ? -1.0 : 0.0;
  return dets[worst] / mean;
}

Hex8Geometry hex8_geometry(const Hex8Coords& X) {
  Hex8Geometry geometry{};
  geometry.volume = 0.0;
  for (int g = 0; g < 8; ++g) {
    const auto p = hex8_gauss_point(g);
    const Hex8ShapeValues s = hex8_shape(p[0], p[1], p[2]);
    const Mat3 J = jacobian(X, s);
    const double det = J.determinant();
    PDAMP_REQUIRE(det > 0.0, "hex8 element: det J = {} <= 0 at Gauss point {} (inverted or degenerate)", det,
                  g);
    const Mat3 J_inv = J.inverse();
    for (int a = 0; a < 8; ++a) {
      // dN/dX_j = dN/dxi_k dxi_k/dX_j
      for (int j = 0; j < 3; ++j) {
        double d = 0.0;
        for (int k = 0; k < 3; ++k) d += s.dN_dxi[a][k] * J_inv(k, j);
        geometry.dN_dX[g][a][j] = d;
      }
    }
    geometry.w_detJ[g] = det;  // Gauss weight 1
    geometry.volume += det;
  }
  return geometry;
}

void hex8_internal_force(const Hex8Geometry& geometry, double lambda, double mu, const Hex8Vector& u,
                         Hex8Vector& force, Hex8Matrix* tangent, double* strain_energy) {
  force.setZero();
  if (tangent) tangent->setZero();
  double energy = 0.0;
  for (int g = 0; g < 8; ++g) {
    const auto& G = geometry.dN_dX[g];
    const double w = geometry.w_detJ[g];
    Tensor3 H{};
    for (int a = 0; a < 8; ++a)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) H[i][j] += u[3 * a + i] * G[a][j];
    const Tensor3 E = green_lagrange_strain(H);
    const Tensor3 S = svk_stress(E, lambda, mu);
    energy += w * svk_energy_density(E, lambda, mu);
    Mat3 F;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) F(i, j) = (i == j ? 1.0 : 0.0) + H[i][j];
    Mat3 S_m;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) S_m(i, j) = S[i][j];
    const Mat3 P = F * S_m;
    // p_a = F dN_a/dX, q_a = S dN_a/dX
    Eigen::Matrix<double, 3, 8> p, q, Gm;
    for (int a = 0; a < 8; ++a) {
      const Eigen::Vector3d Ga(G[a][0], G[a][1], G[a][2]);
      Gm.col(a) = Ga;
      p.col(a) = F * Ga;
      q.col(a) = S_m * Ga;
      force.segment<3>(3 * a) += w * (P * Ga);
    }
    if (!tangent) continue;
    const Mat3 FFt = F * F.transpose();
    // K_{ai,bk} = lambda p_ai p_bk + mu [ (F F^T)_ik (G_a.G_b) + p_bi p_ak ] + (G_a . S G_b) delta_ik,
    // from C_IJKL = lambda d_IJ d_KL + mu (d_IK d_JL + d_IL d_JK).
    for (int a = 0; a < 8; ++a) {
      for (int b = 0; b < 8; ++b) {
        const double gab = Gm.col(a).dot(Gm.col(b));
        const double geo = Gm.col(a).dot(q.col(b));
        Mat3 block =
            lambda * p.col(a) * p.col(b).transpose() + mu * (gab * FFt + p.col(b) * p.col(a).transpose());
        block.diagonal().array() += geo;
        tangent->block<3, 3>(3 * a, 3 * b) += w * block;
      }
    }
  }
  if (strain_energy) *strain_energy = energy;
}

Hex8Result hex8_internal_force_reference(const Hex8Coords& X, const SvkMaterial& material,
                                         const Hex8Vector& u) {
  const double lambda = material.lame_lambda();
  const double mu = material.lame_mu();
  // Voigt order (11, 22, 33, 12, 23, 13), engineering shear strains.
  Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Zero();
  D.topLeftCorner<3, 3>().setConstant(lambda);
  for (int i = 0; i < 3; ++i) D(i, i) += 2.0 * mu;
  for (int i = 3; i < 6; ++i) D(i, i) = mu;
  const int voigt_pair[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {1, 2}, {0, 2}};

  Hex8Result result;
  result.force.setZero();
  result.tangent.setZero();
  for (int g = 0; g < 8; ++g) {
    const auto pt = hex8_gauss_point(g);
    const Hex8ShapeValues s = hex8_shape(pt[0], pt[1], pt[2]);
    const Mat3 J = jacobian(X, s);
    const double det = J.determinant();
    const Mat3 J_inv = J.inverse();
    Eigen::Matrix<double, 8, 3> dN_dxi;
    for (int a = 0; a < 8; ++a)
      for (int j = 0; j < 3; ++j) dN_dxi(a, j) = s.dN_dxi[a][j];
    const Eigen::Matrix<double, 8, 3> dN = dN_dxi * J_inv;  // dN_a/dX_j
    Mat3 F = Mat3::Identity();
    for (int a = 0; a < 8; ++a) F += u.segment<3>(3 * a) * dN.row(a);
    const Mat3 E = 0.5 * (F.transpose() * F - Mat3::Identity());
    Eigen::Matrix<double, 6, 1> E_v;
    for (int r = 0; r < 6; ++r) {
      const int I = voigt_pair[r][0], J2 = voigt_pair[r][1];
      E_v[r] = (r < 3 ? 1.0 : 2.0) * E(I, J2);
    }
    const Eigen::Matrix<double, 6, 1> S_v = D * E_v;
    Mat3 S;
    S << S_v[0], S_v[3], S_v[5], S_v[3], S_v[1], S_v[4], S_v[5], S_v[4], S_v[2];
    // B: dE_v/du, rows in Voigt order; dE_IJ/du_ai = (F_iI dN_a,J + F_iJ dN_a,I)/2.
    Eigen::Matrix<double, 6, 24> B;
    for (int a = 0; a < 8; ++a) {
      for (int i = 0; i < 3; ++i) {
        for (int r = 0; r < 6; ++r) {
          const int I = voigt_pair[r][0], J2 = voigt_pair[r][1];
          B(r, 3 * a + i) = r < 3 ? F(i, I) * dN(a, I) : F(i, I) * dN(a, J2) + F(i, J2) * dN(a, I);
        }
      }
    }
    result.force += det * B.transpose() * S_v;
    result.tangent += det * B.transpose() * D * B;
    // Geometric stiffness with B_NL (9 x 24) and the block-diagonal stress matrix (9 x 9).
    Eigen::Matrix<double, 9, 24> B_nl = Eigen::Matrix<double, 9, 24>::Zero();
    Eigen::Matrix<double, 9, 9> S_big = Eigen::Matrix<double, 9, 9>::Zero();
    for (int i = 0; i < 3; ++i) {
      S_big.block<3, 3>(3 * i, 3 * i) = S;
      for (int a = 0; a < 8; ++a)
        for (int J2 = 0; J2 < 3; ++J2) B_nl(3 * i + J2, 3 * a + i) = dN(a, J2);
    }
    result.tangent += det * B_nl.transpose() * S_big * B_nl;
    result.strain_energy += det * 0.5 * E_v.dot(S_v);
  }
  return result;
}

Hex8ScalarMass hex8_scalar_mass(const Hex8Geometry& geometry, double density) {
  Hex8ScalarMass m = Hex8ScalarMass::Zero();
  for (int g = 0; g < 8; ++g) {
    const auto p = hex8_gauss_point(g);
    const Hex8ShapeValues s = hex8_shape(p[0], p[1], p[2]);
    for (int a = 0; a < 8; ++a)
      for (int b = 0; b < 8; ++b) m(a, b) += density * geometry.w_detJ[g] * s.N[a] * s.N[b];
  }
  return m;
}

void set_lane(Hex8GeometryBatch& batch, int lane, const Hex8Geometry& geometry) {
  for (int g = 0; g < 8; ++g) {
    for (int a = 0; a < 8; ++a)
      for (int j = 0; j < 3; ++j) batch.dN_dX[g][a][j][lane] = geometry.dN_dX[g][a][j];
    batch.w_detJ[g][lane] = geometry.w_detJ[g];
  }
}

void hex8_internal_force_batch(const Hex8GeometryBatch& geometry, double lambda, double mu,
                               Hex8BatchData& data) {
  constexpr int L = n_hex8_lanes;
  for (int a = 0; a < 8; ++a)
    for (int i = 0; i < 3; ++i)
#pragma omp simd
      for (int l = 0; l < L; ++l) data.force[a][i][l] = 0.0;
#pragma omp simd
  for (int l = 0; l < L; ++l) data.strain_energy[l] = 0.0;

  for (int g = 0; g < 8; ++g) {
    const auto& G = geometry.dN_dX[g];
    // All per-Gauss-point arithmetic in one lane loop, so the compiler keeps H, E, S, P in vector registers.
#pragma omp simd
    for (int l = 0; l < L; ++l) {
      double H[3][3] = {};
      for (int a = 0; a < 8; ++a)
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) H[i][j] += data.u[a][i][l] * G[a][j][l];
      double E[3][3];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          E[i][j] = 0.5 * (H[i][j] + H[j][i] + H[0][i] * H[0][j] + H[1][i] * H[1][j] + H[2][i] * H[2][j]);
      const double tr = E[0][0] + E[1][1] + E[2][2];
      double S[3][3];
      double ee = 0.0;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          S[i][j] = 2.0 * mu * E[i][j] + (i == j ? lambda * tr : 0.0);
          ee += E[i][j] * E[i][j];
        }
      const double w = geometry.w_detJ[g][l];
      data.strain_energy[l] += w * (0.5 * lambda * tr * tr + mu * ee);
      // w P = w (I + H) S
      double P[3][3];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          P[i][j] = w * (S[i][j] + H[i][0] * S[0][j] + H[i][1] * S[1][j] + H[i][2] * S[2][j]);
      for (int a = 0; a < 8; ++a)
        for (int i = 0; i < 3; ++i)
          data.force[a][i][l] += P[i][0] * G[a][0][l] + P[i][1] * G[a][1][l] + P[i][2] * G[a][2][l];
    }
  }
}

Vec3 quad4_area_vector(const std::array<Vec3, 4>& X) {
  // For a bilinear patch, int n dA = (d1 x d2)/2 with the diagonals d1 = X2 - X0, d2 = X3 - X1.
  return 0.5 * cross(X[2] - X[0], X[3] - X[1]);
}

namespace {

/// 2x2 Gauss rule on a bilinear quad: calls add(a, N_a, n dA) for each Gauss point and node, with n dA the
/// (unnormalised) area vector dX/ds x dX/dt of the reference face at that point.
template <typename Add>
void quad4_gauss_loop(const std::array<Vec3, 4>& X, Add add) {
  static constexpr double corner[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  const double c = 1.0 / std::sqrt(3.0);
  for (int g = 0; g < 4; ++g) {
    const double s = c * corner[g][0], t = c * corner[g][1];
    double N[4];
    Vec3 dX_ds, dX_dt;
    for (int a = 0; a < 4; ++a) {
      N[a] = 0.25 * (1 + s * corner[a][0]) * (1 + t * corner[a][1]);
      dX_ds += 0.25 * corner[a][0] * (1 + t * corner[a][1]) * X[a];
      dX_dt += 0.25 * corner[a][1] * (1 + s * corner[a][0]) * X[a];
    }
    const Vec3 n_dA = cross(dX_ds, dX_dt);
    for (int a = 0; a < 4; ++a) add(a, N[a], n_dA);
  }
}

}  // namespace

std::array<Vec3, 4> quad4_traction_load(const std::array<Vec3, 4>& X, const Vec3& traction) {
  std::array<Vec3, 4> f{};
  quad4_gauss_loop(X, [&](int a, double N, const Vec3& n_dA) { f[a] += (N * norm(n_dA)) * traction; });
  return f;
}

std::array<Vec3, 4> quad4_pressure_load(const std::array<Vec3, 4>& X, double pressure) {
  std::array<Vec3, 4> f{};
  quad4_gauss_loop(X, [&](int a, double N, const Vec3& n_dA) { f[a] += (-pressure * N) * n_dA; });
  return f;
}

}  // namespace pdamp::fem
