#pragma once
// Closest point of a bilinear quadrilateral to a point (docs/model.md section 4): Newton on the patch, with
// the patch's four straight edges (and so its corners) as the fallback when Newton leaves the parameter
// square or does not converge.
//
// The quad's nodes x_0..x_3 sit at (xi, eta) = (-1,-1), (1,-1), (1,1), (-1,1); x(xi, eta) = sum N_a x_a with
// N_a = (1 + xi xi_a)(1 + eta eta_a)/4. The right-hand rule on the node order gives the face normal
// x_,xi x x_,eta.
#include <algorithm>
#include <array>
#include <cmath>

#include "core/vec3.hpp"

namespace pdamp::coupling {

/// Where on the face the closest point lies.
enum class FaceFeature : unsigned char { interior, edge, corner };

struct QuadProjection {
  Vec3 point;                  ///< closest point on the face
  double xi = 0.0, eta = 0.0;  ///< its local coordinates in [-1, 1]^2
  double distance2 = 0.0;      ///< |point - p|^2
  FaceFeature feature = FaceFeature::interior;
};

inline constexpr double kQuadXi[4] = {-1.0, 1.0, 1.0, -1.0};
inline constexpr double kQuadEta[4] = {-1.0, -1.0, 1.0, 1.0};

/// Bilinear shape functions N_a(xi, eta).
inline std::array<double, 4> quad_shape(double xi, double eta) {
  std::array<double, 4> n;
  for (int a = 0; a < 4; ++a) n[a] = 0.25 * (1.0 + xi * kQuadXi[a]) * (1.0 + eta * kQuadEta[a]);
  return n;
}

inline Vec3 quad_point(const std::array<Vec3, 4>& x, double xi, double eta) {
  const auto n = quad_shape(xi, eta);
  return n[0] * x[0] + n[1] * x[1] + n[2] * x[2] + n[3] * x[3];
}

/// Unit normal x_,xi x x_,eta at (xi, eta).
inline Vec3 quad_normal(const std::array<Vec3, 4>& x, double xi, double eta) {
  const Vec3 d_xi = 0.25 * ((1.0 - eta) * (x[1] - x[0]) + (1.0 + eta) * (x[2] - x[3]));
  const Vec3 d_eta = 0.25 * ((1.0 - xi) * (x[3] - x[0]) + (1.0 + xi) * (x[2] - x[1]));
  const Vec3 n = cross(d_xi, d_eta);
  return (1.0 / norm(n)) * n;
}

/// The bilinear map in monomial form: x(xi, eta) = centre + xi e_xi + eta e_eta + xi eta e_xieta.
struct QuadPatch {
  Vec3 centre, e_xi, e_eta, e_xieta;
};

inline QuadPatch quad_patch(const std::array<Vec3, 4>& x) {
  return {0.25 * (x[0] + x[1] + x[2] + x[3]), 0.25 * ((x[1] - x[0]) + (x[2] - x[3])),
          0.25 * ((x[3] - x[0]) + (x[2] - x[1])), 0.25 * (x[0] - x[1] + x[2] - x[3])};
}

/// Closest point of the bilinear patch to p. Newton minimises |x(xi, eta) - p|^2 / 2 from the centre with
/// the full Hessian (the bilinear map has one second derivative, x_,xi eta); when it converges inside the
/// square (tolerance 1e-12 in xi) the point is interior. Otherwise the minimum lies on the boundary, and the
/// closest of the four edge segments (corners at their ends) is taken. `patch` is quad_patch(x), passed in
/// so that a caller projecting many points on one face computes it once.
inline QuadProjection project_on_quad(const std::array<Vec3, 4>& x, const QuadPatch& patch, const Vec3& p) {
  const Vec3& centre = patch.centre;
  const Vec3& e_xi = patch.e_xi;
  const Vec3& e_eta = patch.e_eta;
  const Vec3& e_xieta = patch.e_xieta;
  double xi = 0.0, eta = 0.0;
  bool converged = false;
  constexpr double kTolerance = 1e-12;
  for (int it = 0; it < 20; ++it) {
    const Vec3 t_xi = e_xi + eta * e_xieta, t_eta = e_eta + xi * e_xieta;
    const Vec3 r = centre + xi * e_xi + eta * e_eta + (xi * eta) * e_xieta - p;
    const double g0 = dot(r, t_xi), g1 = dot(r, t_eta);
    double h00 = dot(t_xi, t_xi), h11 = dot(t_eta, t_eta), h01 = dot(t_xi, t_eta) + dot(r, e_xieta);
    double det = h00 * h11 - h01 * h01;
    if (!(det > 1e-12 * h00 * h11)) {  // indefinite: Gauss-Newton step instead
      h01 = dot(t_xi, t_eta);
      det = h00 * h11 - h01 * h01;
    }
    const double d_xi = -(h11 * g0 - h01 * g1) / det;
    const double d_eta = -(h00 * g1 - h01 * g0) / det;
    xi += d_xi;
    eta += d_eta;
    if (std::abs(xi) > 4.0 || std::abs(eta) > 4.0) break;  // far outside: the boundary decides
    if (std::abs(d_xi) + std::abs(d_eta) < kTolerance) {
      converged = true;
      break;
    }
  }
  QuadProjection best;
  if (converged && std::abs(xi) <= 1.0 + kTolerance && std::abs(eta) <= 1.0 + kTolerance) {
    best.xi = std::clamp(xi, -1.0, 1.0);
    best.eta = std::clamp(eta, -1.0, 1.0);
    best.point = quad_point(x, best.xi, best.eta);
    best.distance2 = norm2(best.point - p);
    best.feature = FaceFeature::interior;
    return best;
  }
  best.distance2 = INFINITY;
  for (int e = 0; e < 4; ++e) {
    const int s = e, t = (e + 1) % 4;
    const Vec3 d = x[t] - x[s];
    const double length2 = norm2(d);
    double u = length2 > 0.0 ? dot(p - x[s], d) / length2 : 0.0;
    u = std::clamp(u, 0.0, 1.0);
    const Vec3 q = x[s] + u * d;
    const double d2 = norm2(q - p);
    if (d2 < best.distance2) {
      best.distance2 = d2;
      best.point = q;
      best.xi = kQuadXi[s] + u * (kQuadXi[t] - kQuadXi[s]);
      best.eta = kQuadEta[s] + u * (kQuadEta[t] - kQuadEta[s]);
      best.feature = (u == 0.0 || u == 1.0) ? FaceFeature::corner : FaceFeature::edge;
    }
  }
  return best;
}

inline QuadProjection project_on_quad(const std::array<Vec3, 4>& x, const Vec3& p) {
  return project_on_quad(x, quad_patch(x), p);
}

}  // namespace pdamp::coupling
