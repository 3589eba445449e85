#pragma once
// The particle-particle contact law of evaluate_contact (contact_law.hpp) for the default combination (no
// adhesion, no rolling resistance), evaluated for kBatchLanes pairs at once on structure-of-arrays lanes so
// that the compiler turns it into SIMD code. The branches of the scalar kernel (open/closed, stick/slip,
// empty history) become selects. evaluate_contact stays the reference; tests/dem check that the two agree.
#include <cmath>
#include <cstdint>

#include "dem/contact_law.hpp"

namespace pdamp::dem {

inline constexpr int kBatchLanes = 8;

/// Inputs and outputs of up to kBatchLanes pairs, one lane each. Unused lanes must hold harmless values
/// (ContactBatch::clear_lane).
struct alignas(64) ContactBatch {
  // Geometry and kinematics: d = x_j - x_i, the touching distance r_i + r_j, the radii, the relative velocity
  // of the centres v_i - v_j, and both spins.
  double dx[kBatchLanes], dy[kBatchLanes], dz[kBatchLanes];
  double touch[kBatchLanes], r_i[kBatchLanes], r_j[kBatchLanes];
  double vx[kBatchLanes], vy[kBatchLanes], vz[kBatchLanes];
  double wix[kBatchLanes], wiy[kBatchLanes], wiz[kBatchLanes];
  double wjx[kBatchLanes], wjy[kBatchLanes], wjz[kBatchLanes];
  double damping[kBatchLanes];
  // History in (and out): g_T, f_CT, P, g_N; `active` as 1.0 / 0.0.
  double gtx[kBatchLanes], gty[kBatchLanes], gtz[kBatchLanes];
  double ftx[kBatchLanes], fty[kBatchLanes], ftz[kBatchLanes];
  double repulsion[kBatchLanes], gap[kBatchLanes], active[kBatchLanes];
  // Outputs: force on i, torques on i and j, touching flag, dissipation.
  double fx[kBatchLanes], fy[kBatchLanes], fz[kBatchLanes];
  double tix[kBatchLanes], tiy[kBatchLanes], tiz[kBatchLanes];
  double tjx[kBatchLanes], tjy[kBatchLanes], tjz[kBatchLanes];
  double touching[kBatchLanes];
  double dissipated_normal[kBatchLanes], dissipated_friction[kBatchLanes];
  // Where each lane goes.
  std::uint32_t pair[kBatchLanes];
  std::uint32_t i[kBatchLanes], j[kBatchLanes];
  int n = 0;

  void clear_lane(int l) {
    dx[l] = 1.0, dy[l] = dz[l] = 0.0;
    touch[l] = r_i[l] = r_j[l] = 0.5;
    vx[l] = vy[l] = vz[l] = wix[l] = wiy[l] = wiz[l] = wjx[l] = wjy[l] = wjz[l] = 0.0;
    damping[l] = 0.0;
    gtx[l] = gty[l] = gtz[l] = ftx[l] = fty[l] = ftz[l] = 0.0;
    repulsion[l] = gap[l] = active[l] = 0.0;
  }
};

/// Evaluates every lane of the batch: the same formulas as evaluate_contact<false, false, kLedger>, with the
/// gap of the previous step taken from the history for active pairs and from x - dt v otherwise.
template <bool kLedger>
inline void evaluate_batch(ContactBatch& b, const ContactLaw& law, double dt) {
  const double k_n = law.normal_stiffness, k_t = law.tangential_stiffness, mu = law.friction;
  const double inverse_k_t = 1.0 / k_t;
#pragma omp simd
  for (int l = 0; l < kBatchLanes; ++l) {
    const double dist = std::sqrt(b.dx[l] * b.dx[l] + b.dy[l] * b.dy[l] + b.dz[l] * b.dz[l]);
    const double inverse = 1.0 / dist;
    const double nx = inverse * b.dx[l], ny = inverse * b.dy[l], nz = inverse * b.dz[l];
    const double g = dist - b.touch[l];
    const double lever_i = b.r_i[l] + 0.5 * g, lever_j = b.r_j[l] + 0.5 * g;
    // v_rel = v_i - v_j + omega_i x lever_i n + omega_j x lever_j n
    const double ax = lever_i * nx, ay = lever_i * ny, az = lever_i * nz;
    const double bx = lever_j * nx, by = lever_j * ny, bz = lever_j * nz;
    const double vrx = b.vx[l] + (b.wiy[l] * az - b.wiz[l] * ay) + (b.wjy[l] * bz - b.wjz[l] * by);
    const double vry = b.vy[l] + (b.wiz[l] * ax - b.wix[l] * az) + (b.wjz[l] * bx - b.wjx[l] * bz);
    const double vrz = b.vz[l] + (b.wix[l] * ay - b.wiy[l] * ax) + (b.wjx[l] * by - b.wjy[l] * bx);
    const double v_n = vrx * nx + vry * ny + vrz * nz;
    const double vtx = vrx - v_n * nx, vty = vry - v_n * ny, vtz = vrz - v_n * nz;
    const bool touching = g <= 0.0;
    const double d = b.damping[l];

    // Normal law with the tension cut-off.
    const double spring_dashpot = k_n * g - d * v_n;
    const double repulsion = (touching && spring_dashpot < 0.0) ? -spring_dashpot : 0.0;

    // Tangential history: rotate into the tangent plane keeping its length, advance, Coulomb limit.
    const double hx = b.gtx[l], hy = b.gty[l], hz = b.gtz[l];
    const double length2 = hx * hx + hy * hy + hz * hz;
    const double h_n = hx * nx + hy * ny + hz * nz;
    const double px = hx - h_n * nx, py = hy - h_n * ny, pz = hz - h_n * nz;
    const double projected2 = px * px + py * py + pz * pz;
    const double scale = projected2 > 0.0 ? std::sqrt(length2 / (projected2 > 0.0 ? projected2 : 1.0)) : 0.0;
    double gx = scale * px + dt * vtx, gy = scale * py + dt * vty, gz = scale * pz + dt * vtz;
    double fx = -(k_t * gx + d * vtx), fy = -(k_t * gy + d * vty), fz = -(k_t * gz + d * vtz);
    const double force2 = fx * fx + fy * fy + fz * fz;
    const double bound = mu * repulsion;
    const bool slip = force2 > bound * bound;
    const double limit = slip ? bound / std::sqrt(force2 > 0.0 ? force2 : 1.0) : 1.0;
    fx *= limit, fy *= limit, fz *= limit;
    if (slip) {
      gx = -inverse_k_t * (fx + d * vtx), gy = -inverse_k_t * (fy + d * vty),
      gz = -inverse_k_t * (fz + d * vtz);
    }
    if (!touching) {
      gx = gy = gz = 0.0;
      fx = fy = fz = 0.0;
    }
    const double cx = ny * fz - nz * fy, cy = nz * fx - nx * fz, cz = nx * fy - ny * fx;

    if constexpr (kLedger) {
      const double ox = b.dx[l] - dt * -b.vx[l], oy = b.dy[l] - dt * -b.vy[l], oz = b.dz[l] - dt * -b.vz[l];
      const double gap_before =
          b.active[l] != 0.0 ? b.gap[l] : std::sqrt(ox * ox + oy * oy + oz * oz) - b.touch[l];
      const double overlap = g < 0.0 ? g : 0.0, overlap_before = gap_before < 0.0 ? gap_before : 0.0;
      b.dissipated_normal[l] = -0.5 * (b.repulsion[l] + repulsion) * (g - gap_before) -
                               0.5 * k_n * (overlap * overlap - overlap_before * overlap_before);
      b.dissipated_friction[l] =
          -0.5 * dt * ((b.ftx[l] + fx) * vrx + (b.fty[l] + fy) * vry + (b.ftz[l] + fz) * vrz) -
          0.5 * k_t * ((gx * gx + gy * gy + gz * gz) - length2);
    }
    b.fx[l] = fx - repulsion * nx, b.fy[l] = fy - repulsion * ny, b.fz[l] = fz - repulsion * nz;
    b.tix[l] = lever_i * cx, b.tiy[l] = lever_i * cy, b.tiz[l] = lever_i * cz;
    b.tjx[l] = lever_j * cx, b.tjy[l] = lever_j * cy, b.tjz[l] = lever_j * cz;
    b.gtx[l] = gx, b.gty[l] = gy, b.gtz[l] = gz;
    b.ftx[l] = fx, b.fty[l] = fy, b.ftz[l] = fz;
    b.repulsion[l] = repulsion;
    b.gap[l] = g;
    b.touching[l] = touching ? 1.0 : 0.0;
  }
}

}  // namespace pdamp::dem
