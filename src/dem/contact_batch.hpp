#pragma once
// The particle-particle contact law of evaluate_contact (contact_law.hpp) for the default combination (no
// adhesion, no rolling resistance), evaluated for kPairLanes consecutive pairs of the neighbour list at once,
// so that the compiler turns it into SIMD code. The particle state is gathered by index, the pair histories
// are loaded and stored as whole columns (pair_history.hpp). Every pair of the list goes through the kernel,
// touching or not: the branches of the scalar kernel (open/closed, stick/slip, empty history) become selects,
// and a pair that is apart now and was apart before comes out with exactly zero force, zero history and zero
// dissipation. evaluate_contact stays the reference; tests/dem check that the two agree.
#include <cmath>
#include <cstdint>
#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>
#define PDAMP_PAIR_KERNEL_AVX512 1
#endif

#include "dem/contact_law.hpp"
#include "dem/particles.hpp"

namespace pdamp::dem {

inline constexpr int kPairLanes = 8;

/// Read-only particle state as flat arrays: x, v and omega hold three entries per particle.
struct ParticleArrays {
  const double* x = nullptr;
  const double* v = nullptr;  ///< half-step velocities during a step
  const double* w = nullptr;
  const double* r = nullptr;
};

/// kPairLanes consecutive pairs: pointers to the first pair's entries. The history columns are read and
/// written.
struct PairChunk {
  const Index* owner = nullptr;    ///< i of each pair (the row)
  const Index* partner = nullptr;  ///< j > i
  const double* damping = nullptr;
  double *gtx = nullptr, *gty = nullptr, *gtz = nullptr;
  double *ftx = nullptr, *fty = nullptr, *ftz = nullptr;
  double *repulsion = nullptr, *gap = nullptr;            ///< gap <= 0: touching at the last step
  std::uint8_t* engaged = nullptr;                        ///< adhesion only
  double *rax = nullptr, *ray = nullptr, *raz = nullptr;  ///< rolling only: theta_R
  double *rmx = nullptr, *rmy = nullptr, *rmz = nullptr;  ///< and m_R
};

/// What each pair of a chunk does: force on i (j receives the opposite), torques on i and j, dissipation.
struct alignas(64) ChunkResult {
  double fx[kPairLanes], fy[kPairLanes], fz[kPairLanes];
  double tix[kPairLanes], tiy[kPairLanes], tiz[kPairLanes];
  double tjx[kPairLanes], tjy[kPairLanes], tjz[kPairLanes];
  double dissipated_normal[kPairLanes], dissipated_friction[kPairLanes];
  double dissipated_rolling[kPairLanes], dissipated_adhesion[kPairLanes];  ///< the general kernel only
};

/// Evaluates the kPairLanes pairs of the chunk (portable form, vectorised by the compiler): the formulas of
/// evaluate_contact<false, false, kLedger>. The gap column must hold every pair's gap at the previous step,
/// touching or not: the kernel stores it for every lane, and the list build sets it from x - dt v for the
/// pairs it adds.
template <bool kLedger>
inline unsigned evaluate_pair_chunk_portable(const ParticleArrays& p, const PairChunk& c,
                                             const ContactLaw& law, double dt, ChunkResult& out) {
  const double k_n = law.normal_stiffness, k_t = law.tangential_stiffness, mu = law.friction;
  const double inverse_k_t = 1.0 / k_t;
  const double* const x = p.x;
  const double* const v = p.v;
  const double* const w = p.w;
  const double* const r = p.r;
  // Local copies of the column pointers: the stores through them could otherwise alias the struct.
  const Index* const owner = c.owner;
  const Index* const partner = c.partner;
  const double* const damping = c.damping;
  double* const hgx = c.gtx;
  double* const hgy = c.gty;
  double* const hgz = c.gtz;
  double* const hfx = c.ftx;
  double* const hfy = c.fty;
  double* const hfz = c.ftz;
  double* const hrep = c.repulsion;
  double* const hgap = c.gap;
#pragma omp simd
  for (int l = 0; l < kPairLanes; ++l) {
    const Index a = owner[l], b = partner[l];
    const Index a3 = 3 * a, b3 = 3 * b;
    const double dx = x[b3] - x[a3], dy = x[b3 + 1] - x[a3 + 1], dz = x[b3 + 2] - x[a3 + 2];
    const double r_i = r[a], r_j = r[b];
    const double touch = r_i + r_j;
    const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inverse = 1.0 / dist;
    const double nx = inverse * dx, ny = inverse * dy, nz = inverse * dz;
    const double g = dist - touch;
    const double lever_i = r_i + 0.5 * g, lever_j = r_j + 0.5 * g;
    // v_rel = v_i - v_j + omega_i x lever_i n + omega_j x lever_j n
    const double ax = lever_i * nx, ay = lever_i * ny, az = lever_i * nz;
    const double bx = lever_j * nx, by = lever_j * ny, bz = lever_j * nz;
    const double vx = v[a3] - v[b3], vy = v[a3 + 1] - v[b3 + 1], vz = v[a3 + 2] - v[b3 + 2];
    const double wix = w[a3], wiy = w[a3 + 1], wiz = w[a3 + 2];
    const double wjx = w[b3], wjy = w[b3 + 1], wjz = w[b3 + 2];
    const double vrx = vx + (wiy * az - wiz * ay) + (wjy * bz - wjz * by);
    const double vry = vy + (wiz * ax - wix * az) + (wjz * bx - wjx * bz);
    const double vrz = vz + (wix * ay - wiy * ax) + (wjx * by - wjy * bx);
    const double v_n = vrx * nx + vry * ny + vrz * nz;
    const double vtx = vrx - v_n * nx, vty = vry - v_n * ny, vtz = vrz - v_n * nz;
    const bool touching = g <= 0.0;
    const double d = damping[l];

    // Normal law with the tension cut-off.
    const double spring_dashpot = k_n * g - d * v_n;
    const double repulsion = (touching && spring_dashpot < 0.0) ? -spring_dashpot : 0.0;

    // Tangential history: rotate into the tangent plane keeping its length, advance, Coulomb limit.
    const double hx = hgx[l], hy = hgy[l], hz = hgz[l];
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
      const double gap_before = hgap[l];
      const double overlap = g < 0.0 ? g : 0.0, overlap_before = gap_before < 0.0 ? gap_before : 0.0;
      out.dissipated_normal[l] = -0.5 * (hrep[l] + repulsion) * (g - gap_before) -
                                 0.5 * k_n * (overlap * overlap - overlap_before * overlap_before);
      out.dissipated_friction[l] =
          -0.5 * dt * ((hfx[l] + fx) * vrx + (hfy[l] + fy) * vry + (hfz[l] + fz) * vrz) -
          0.5 * k_t * ((gx * gx + gy * gy + gz * gz) - length2);
    }
    out.fx[l] = fx - repulsion * nx, out.fy[l] = fy - repulsion * ny, out.fz[l] = fz - repulsion * nz;
    out.tix[l] = lever_i * cx, out.tiy[l] = lever_i * cy, out.tiz[l] = lever_i * cz;
    out.tjx[l] = lever_j * cx, out.tjy[l] = lever_j * cy, out.tjz[l] = lever_j * cz;
    hgx[l] = gx, hgy[l] = gy, hgz[l] = gz;
    hfx[l] = fx, hfy[l] = fy, hfz[l] = fz;
    hrep[l] = repulsion;
    hgap[l] = g;
  }
  unsigned mask = 0;
  for (int l = 0; l < kPairLanes; ++l) mask |= (hgap[l] <= 0.0 ? 1u : 0u) << l;
  return mask;
}

/// Every combination of laws (adhesion, rolling resistance), the formulas of evaluate_contact<kAdhesion,
/// kRolling, kLedger> for kPairLanes pairs in the lanes, every branch a select (portable form; the compiler
/// vectorises what it can). Adhesion reads and writes the engaged column, rolling resistance the rolling
/// columns; the gap column must hold every pair's gap at the previous step, as for the default kernel. A pair
/// that is apart, was apart and is not engaged comes out with zero force, history and dissipation. Returns
/// the lanes whose contact acts (touching, or engaged within the adhesion range) as a bit mask.
template <bool kAdhesion, bool kRolling, bool kLedger>
inline unsigned evaluate_pair_chunk_general(const ParticleArrays& p, const PairChunk& c,
                                            const ContactLaw& law, double dt, ChunkResult& out) {
  const double k_n = law.normal_stiffness, k_t = law.tangential_stiffness, mu = law.friction;
  const double inverse_k_t = 1.0 / k_t;
  const double four_pi_gamma = kAdhesion ? 4.0 * 3.14159265358979323846 * law.surface_energy : 0.0;
  const double d_adh = kAdhesion ? law.adhesion_distance : 1.0;
  const double mu_r = kRolling ? law.rolling_friction : 0.0;
  const double* const x = p.x;
  const double* const v = p.v;
  const double* const w = p.w;
  const double* const r = p.r;
  const Index* const owner = c.owner;
  const Index* const partner = c.partner;
  const double* const damping = c.damping;
  double* const hgx = c.gtx;
  double* const hgy = c.gty;
  double* const hgz = c.gtz;
  double* const hfx = c.ftx;
  double* const hfy = c.fty;
  double* const hfz = c.ftz;
  double* const hrep = c.repulsion;
  double* const hgap = c.gap;
  std::uint8_t* const hen = c.engaged;
  double* const hax = c.rax;
  double* const hay = c.ray;
  double* const haz = c.raz;
  double* const hmx = c.rmx;
  double* const hmy = c.rmy;
  double* const hmz = c.rmz;
  // The particle state first, lane by lane into contiguous arrays: the loop below then has only unit-stride
  // loads, which the compiler vectorises fully (GCC 12 emulates gathers for this processor).
  alignas(64) double sdx[kPairLanes], sdy[kPairLanes], sdz[kPairLanes], sri[kPairLanes], srj[kPairLanes];
  alignas(64) double svx[kPairLanes], svy[kPairLanes], svz[kPairLanes];
  alignas(64) double swix[kPairLanes], swiy[kPairLanes], swiz[kPairLanes];
  alignas(64) double swjx[kPairLanes], swjy[kPairLanes], swjz[kPairLanes];
  for (int l = 0; l < kPairLanes; ++l) {
    const Index a3 = 3 * owner[l], b3 = 3 * partner[l];
    sdx[l] = x[b3] - x[a3], sdy[l] = x[b3 + 1] - x[a3 + 1], sdz[l] = x[b3 + 2] - x[a3 + 2];
    sri[l] = r[owner[l]], srj[l] = r[partner[l]];
    svx[l] = v[a3] - v[b3], svy[l] = v[a3 + 1] - v[b3 + 1], svz[l] = v[a3 + 2] - v[b3 + 2];
    swix[l] = w[a3], swiy[l] = w[a3 + 1], swiz[l] = w[a3 + 2];
    swjx[l] = w[b3], swjy[l] = w[b3 + 1], swjz[l] = w[b3 + 2];
  }
  unsigned acting = 0;
#pragma omp simd reduction(| : acting)
  for (int l = 0; l < kPairLanes; ++l) {
    const double dx = sdx[l], dy = sdy[l], dz = sdz[l];
    const double r_i = sri[l], r_j = srj[l];
    const double touch = r_i + r_j;
    const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inverse = 1.0 / dist;
    const double nx = inverse * dx, ny = inverse * dy, nz = inverse * dz;
    const double g = dist - touch;
    const double lever_i = r_i + 0.5 * g, lever_j = r_j + 0.5 * g;
    const double ax = lever_i * nx, ay = lever_i * ny, az = lever_i * nz;
    const double bx = lever_j * nx, by = lever_j * ny, bz = lever_j * nz;
    const double vx = svx[l], vy = svy[l], vz = svz[l];
    const double wix = swix[l], wiy = swiy[l], wiz = swiz[l];
    const double wjx = swjx[l], wjy = swjy[l], wjz = swjz[l];
    const double vrx = vx + (wiy * az - wiz * ay) + (wjy * bz - wjz * by);
    const double vry = vy + (wiz * ax - wix * az) + (wjz * bx - wjx * bz);
    const double vrz = vz + (wix * ay - wiy * ax) + (wjx * by - wjy * bx);
    const double v_n = vrx * nx + vry * ny + vrz * nz;
    const double vtx = vrx - v_n * nx, vty = vry - v_n * ny, vtz = vrz - v_n * nz;
    const bool touching = g <= 0.0;
    const double d = damping[l];
    const double r_eff = r_i * r_j / touch;
    const double gap_before = hgap[l];

    // Normal law with the tension cut-off.
    const double spring_dashpot = k_n * g - d * v_n;
    const double repulsion = (touching && spring_dashpot < 0.0) ? -spring_dashpot : 0.0;

    // Tangential history: rotate into the tangent plane keeping its length, advance, Coulomb limit.
    const double hx = hgx[l], hy = hgy[l], hz = hgz[l];
    const double length2 = hx * hx + hy * hy + hz * hz;
    const double h_n = hx * nx + hy * ny + hz * nz;
    const double px = hx - h_n * nx, py = hy - h_n * ny, pz = hz - h_n * nz;
    const double projected2 = px * px + py * py + pz * pz;
    const double scale = length2 == 0.0     ? 1.0
                         : projected2 > 0.0 ? std::sqrt(length2 / (projected2 > 0.0 ? projected2 : 1.0))
                                            : 0.0;
    double gx = scale * px + dt * vtx, gy = scale * py + dt * vty, gz = scale * pz + dt * vtz;
    double fx = -(k_t * gx + d * vtx), fy = -(k_t * gy + d * vty), fz = -(k_t * gz + d * vtz);
    const double force2 = fx * fx + fy * fy + fz * fz;
    const double bound = mu * repulsion;
    const bool slip = force2 > bound * bound;
    const double limit = slip ? bound / std::sqrt(force2 > 0.0 ? force2 : 1.0) : 1.0;
    fx *= limit, fy *= limit, fz *= limit;
    // Selects rather than branches, so that the loop vectorises.
    gx = slip ? -inverse_k_t * (fx + d * vtx) : gx;
    gy = slip ? -inverse_k_t * (fy + d * vty) : gy;
    gz = slip ? -inverse_k_t * (fz + d * vtz) : gz;
    gx = touching ? gx : 0.0, gy = touching ? gy : 0.0, gz = touching ? gz : 0.0;
    fx = touching ? fx : 0.0, fy = touching ? fy : 0.0, fz = touching ? fz : 0.0;
    const double cx = ny * fz - nz * fy, cy = nz * fx - nx * fz, cz = nx * fy - ny * fx;
    double tix = lever_i * cx, tiy = lever_i * cy, tiz = lever_i * cz;
    double tjx = lever_j * cx, tjy = lever_j * cy, tjz = lever_j * cz;

    // Rolling resistance: the same spring-dashpot on theta_R, driven by the tangential part of the spin.
    double rx = 0.0, ry = 0.0, rz = 0.0, mx = 0.0, my = 0.0, mz = 0.0;
    double ra2_before = 0.0, mbx = 0.0, mby = 0.0, mbz = 0.0;
    const double sx = wix - wjx, sy = wiy - wjy, sz = wiz - wjz;
    if constexpr (kRolling) {
      const double qx = hax[l], qy = hay[l], qz = haz[l];
      mbx = hmx[l], mby = hmy[l], mbz = hmz[l];
      ra2_before = qx * qx + qy * qy + qz * qz;
      const double q_n = qx * nx + qy * ny + qz * nz;
      const double ux = qx - q_n * nx, uy = qy - q_n * ny, uz = qz - q_n * nz;
      const double u2 = ux * ux + uy * uy + uz * uz;
      const double rescale = ra2_before == 0.0 ? 1.0
                             : u2 > 0.0        ? std::sqrt(ra2_before / (u2 > 0.0 ? u2 : 1.0))
                                               : 0.0;
      const double s_n = sx * nx + sy * ny + sz * nz;
      const double stx = sx - s_n * nx, sty = sy - s_n * ny, stz = sz - s_n * nz;
      const double r2 = r_eff * r_eff;
      const double k_r = k_t * r2, d_r = d * r2;
      rx = rescale * ux + dt * stx, ry = rescale * uy + dt * sty, rz = rescale * uz + dt * stz;
      mx = -(k_r * rx + d_r * stx), my = -(k_r * ry + d_r * sty), mz = -(k_r * rz + d_r * stz);
      const double m2 = mx * mx + my * my + mz * mz;
      const double m_bound = mu_r * r_eff * repulsion;
      const bool roll_slip = m2 > m_bound * m_bound;
      const double m_limit = roll_slip ? m_bound / std::sqrt(m2 > 0.0 ? m2 : 1.0) : 1.0;
      mx *= m_limit, my *= m_limit, mz *= m_limit;
      const double inverse_k_r = inverse_k_t / r2;
      rx = roll_slip ? -inverse_k_r * (mx + d_r * stx) : rx;
      ry = roll_slip ? -inverse_k_r * (my + d_r * sty) : ry;
      rz = roll_slip ? -inverse_k_r * (mz + d_r * stz) : rz;
      rx = touching ? rx : 0.0, ry = touching ? ry : 0.0, rz = touching ? rz : 0.0;
      mx = touching ? mx : 0.0, my = touching ? my : 0.0, mz = touching ? mz : 0.0;
      tix += mx, tiy += my, tiz += mz;
      tjx -= mx, tjy -= my, tjz -= mz;
      hax[l] = rx, hay[l] = ry, haz[l] = rz;
      hmx[l] = mx, hmy[l] = my, hmz[l] = mz;
    }

    // Adhesion: engaged by a touch, released at the end of the range; F_po (1 - g / d_adh) in the tail.
    double attraction = 0.0;
    bool engaged = false;
    if constexpr (kAdhesion) {
      const bool engaged_before = hen[l] != 0;
      engaged = touching || (engaged_before && g < d_adh);
      const double pull_off = four_pi_gamma * r_eff;
      const double tail = g < d_adh ? g : d_adh;
      attraction = !engaged ? 0.0 : touching ? pull_off : pull_off * (1.0 - tail / d_adh);
      if constexpr (kLedger) {
        const double tail_before = gap_before < d_adh ? gap_before : d_adh;
        const double attraction_before = !engaged_before     ? 0.0
                                         : gap_before <= 0.0 ? pull_off
                                                             : pull_off * (1.0 - tail_before / d_adh);
        const double potential_before =
            !engaged_before     ? 0.0
            : gap_before <= 0.0 ? pull_off * gap_before
                                : pull_off * (tail_before - 0.5 * tail_before * tail_before / d_adh);
        const double potential = !engaged   ? 0.0
                                 : touching ? pull_off * g
                                            : pull_off * (tail - 0.5 * tail * tail / d_adh);
        out.dissipated_adhesion[l] =
            0.5 * (attraction_before + attraction) * (g - gap_before) - (potential - potential_before);
      }
      hen[l] = engaged ? 1 : 0;
    }

    if constexpr (kLedger) {
      const double overlap = g < 0.0 ? g : 0.0, overlap_before = gap_before < 0.0 ? gap_before : 0.0;
      out.dissipated_normal[l] = -0.5 * (hrep[l] + repulsion) * (g - gap_before) -
                                 0.5 * k_n * (overlap * overlap - overlap_before * overlap_before);
      out.dissipated_friction[l] =
          -0.5 * dt * ((hfx[l] + fx) * vrx + (hfy[l] + fy) * vry + (hfz[l] + fz) * vrz) -
          0.5 * k_t * ((gx * gx + gy * gy + gz * gz) - length2);
      if constexpr (kRolling) {
        out.dissipated_rolling[l] = -0.5 * dt * ((mbx + mx) * sx + (mby + my) * sy + (mbz + mz) * sz) -
                                    0.5 * k_t * r_eff * r_eff * ((rx * rx + ry * ry + rz * rz) - ra2_before);
      }
    }
    out.fx[l] = fx + (attraction - repulsion) * nx, out.fy[l] = fy + (attraction - repulsion) * ny,
    out.fz[l] = fz + (attraction - repulsion) * nz;
    out.tix[l] = tix, out.tiy[l] = tiy, out.tiz[l] = tiz;
    out.tjx[l] = tjx, out.tjy[l] = tjy, out.tjz[l] = tjz;
    hgx[l] = gx, hgy[l] = gy, hgz[l] = gz;
    hfx[l] = fx, hfy[l] = fy, hfz[l] = fz;
    hrep[l] = repulsion;
    hgap[l] = g;
    acting |= (touching || engaged ? 1u : 0u) << l;
  }
  return acting;
}

#if PDAMP_PAIR_KERNEL_AVX512
// GCC 12 reports the intrinsics' own placeholder vectors (_mm512_undefined_pd) as maybe uninitialised.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
/// The start shared by the AVX-512 kernels: the pairs' indices (i, j and 3 i, 3 j for the gathers), the
/// centre distance d = x_j - x_i, the radii, |d| and the gap g = |d| - (r_i + r_j). One function, so that
/// skip_apart_chunk_avx512 stores exactly the gaps the full kernel would.
struct ChunkGeometry {
  __m256i ia, ib, a3, b3;
  __m512d dx, dy, dz, r_i, r_j, dist, g;
};
inline ChunkGeometry chunk_geometry_avx512(const ParticleArrays& p, const Index* owner,
                                           const Index* partner) {
  ChunkGeometry q;
  q.ia = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(owner));
  q.ib = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(partner));
  q.a3 = _mm256_add_epi32(_mm256_add_epi32(q.ia, q.ia), q.ia);
  q.b3 = _mm256_add_epi32(_mm256_add_epi32(q.ib, q.ib), q.ib);
  auto gather = [](const double* base, __m256i index) { return _mm512_i32gather_pd(index, base, 8); };
  q.dx = _mm512_sub_pd(gather(p.x, q.b3), gather(p.x, q.a3));
  q.dy = _mm512_sub_pd(gather(p.x + 1, q.b3), gather(p.x + 1, q.a3));
  q.dz = _mm512_sub_pd(gather(p.x + 2, q.b3), gather(p.x + 2, q.a3));
  q.r_i = gather(p.r, q.ia), q.r_j = gather(p.r, q.ib);
  q.dist =
      _mm512_sqrt_pd(_mm512_fmadd_pd(q.dx, q.dx, _mm512_fmadd_pd(q.dy, q.dy, _mm512_mul_pd(q.dz, q.dz))));
  q.g = _mm512_sub_pd(q.dist, _mm512_add_pd(q.r_i, q.r_j));
  return q;
}

/// The same kernel written with AVX-512 intrinsics: the eight lanes are one register, and the particle state
/// is fetched with hardware gathers. (GCC 12 does not vectorise the portable loop with gathers for this
/// processor, and spills its two-register form heavily.) tests/dem check that the two forms agree.
template <bool kLedger>
inline unsigned evaluate_pair_chunk_avx512(const ParticleArrays& p, const PairChunk& c, const ContactLaw& law,
                                           double dt, ChunkResult& out) {
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0), half = _mm512_set1_pd(0.5);
  const __m512d k_n = _mm512_set1_pd(law.normal_stiffness), k_t = _mm512_set1_pd(law.tangential_stiffness);
  const __m512d mu = _mm512_set1_pd(law.friction), step = _mm512_set1_pd(dt);
  const __m512d inverse_k_t = _mm512_set1_pd(1.0 / law.tangential_stiffness);
  const ChunkGeometry q = chunk_geometry_avx512(p, c.owner, c.partner);
  const __m256i a3 = q.a3, b3 = q.b3;
  auto gather = [](const double* base, __m256i index) { return _mm512_i32gather_pd(index, base, 8); };
  auto mul = [](__m512d u, __m512d w) { return _mm512_mul_pd(u, w); };
  auto add = [](__m512d u, __m512d w) { return _mm512_add_pd(u, w); };
  auto sub = [](__m512d u, __m512d w) { return _mm512_sub_pd(u, w); };
  auto fma = [](__m512d u, __m512d w, __m512d s) { return _mm512_fmadd_pd(u, w, s); };    // u w + s
  auto fms = [](__m512d u, __m512d w, __m512d s) { return _mm512_fmsub_pd(u, w, s); };    // u w - s
  auto fnma = [](__m512d u, __m512d w, __m512d s) { return _mm512_fnmadd_pd(u, w, s); };  // s - u w
  auto dot3 = [&](__m512d ux, __m512d uy, __m512d uz, __m512d wx, __m512d wy, __m512d wz) {
    return fma(ux, wx, fma(uy, wy, mul(uz, wz)));
  };

  const __m512d dx = q.dx, dy = q.dy, dz = q.dz, r_i = q.r_i, r_j = q.r_j, g = q.g;
  const __m512d inverse = _mm512_div_pd(one, q.dist);
  const __m512d nx = mul(inverse, dx), ny = mul(inverse, dy), nz = mul(inverse, dz);
  const __m512d lever_i = fma(half, g, r_i), lever_j = fma(half, g, r_j);
  const __m512d ax = mul(lever_i, nx), ay = mul(lever_i, ny), az = mul(lever_i, nz);
  const __m512d bx = mul(lever_j, nx), by = mul(lever_j, ny), bz = mul(lever_j, nz);
  const __m512d vx = sub(gather(p.v, a3), gather(p.v, b3));
  const __m512d vy = sub(gather(p.v + 1, a3), gather(p.v + 1, b3));
  const __m512d vz = sub(gather(p.v + 2, a3), gather(p.v + 2, b3));
  const __m512d wix = gather(p.w, a3), wiy = gather(p.w + 1, a3), wiz = gather(p.w + 2, a3);
  const __m512d wjx = gather(p.w, b3), wjy = gather(p.w + 1, b3), wjz = gather(p.w + 2, b3);
  // v_rel = v_i - v_j + omega_i x lever_i n + omega_j x lever_j n
  const __m512d vrx = add(add(vx, fms(wiy, az, mul(wiz, ay))), fms(wjy, bz, mul(wjz, by)));
  const __m512d vry = add(add(vy, fms(wiz, ax, mul(wix, az))), fms(wjz, bx, mul(wjx, bz)));
  const __m512d vrz = add(add(vz, fms(wix, ay, mul(wiy, ax))), fms(wjx, by, mul(wjy, bx)));
  const __m512d v_n = dot3(vrx, vry, vrz, nx, ny, nz);
  const __m512d vtx = fnma(v_n, nx, vrx), vty = fnma(v_n, ny, vry), vtz = fnma(v_n, nz, vrz);
  const __mmask8 touching = _mm512_cmp_pd_mask(g, zero, _CMP_LE_OQ);
  const __m512d d = _mm512_loadu_pd(c.damping);

  // Normal law with the tension cut-off.
  const __m512d spring_dashpot = fms(k_n, g, mul(d, v_n));
  const __mmask8 pushing = touching & _mm512_cmp_pd_mask(spring_dashpot, zero, _CMP_LT_OQ);
  const __m512d repulsion = _mm512_maskz_sub_pd(pushing, zero, spring_dashpot);

  // Tangential history: rotate into the tangent plane keeping its length, advance, Coulomb limit.
  const __m512d hx = _mm512_loadu_pd(c.gtx), hy = _mm512_loadu_pd(c.gty), hz = _mm512_loadu_pd(c.gtz);
  const __m512d length2 = dot3(hx, hy, hz, hx, hy, hz);
  const __m512d h_n = dot3(hx, hy, hz, nx, ny, nz);
  const __m512d px = fnma(h_n, nx, hx), py = fnma(h_n, ny, hy), pz = fnma(h_n, nz, hz);
  const __m512d projected2 = dot3(px, py, pz, px, py, pz);
  const __mmask8 has_history = _mm512_cmp_pd_mask(projected2, zero, _CMP_GT_OQ);
  const __m512d scale = _mm512_maskz_sqrt_pd(
      has_history, _mm512_div_pd(length2, _mm512_mask_mov_pd(one, has_history, projected2)));
  __m512d gx = fma(scale, px, mul(step, vtx)), gy = fma(scale, py, mul(step, vty)),
          gz = fma(scale, pz, mul(step, vtz));
  __m512d fx = _mm512_sub_pd(zero, fma(k_t, gx, mul(d, vtx)));
  __m512d fy = _mm512_sub_pd(zero, fma(k_t, gy, mul(d, vty)));
  __m512d fz = _mm512_sub_pd(zero, fma(k_t, gz, mul(d, vtz)));
  const __m512d force2 = dot3(fx, fy, fz, fx, fy, fz);
  const __m512d bound = mul(mu, repulsion);
  const __mmask8 slip = _mm512_cmp_pd_mask(force2, mul(bound, bound), _CMP_GT_OQ);
  const __mmask8 positive = _mm512_cmp_pd_mask(force2, zero, _CMP_GT_OQ);
  const __m512d limit =
      _mm512_mask_div_pd(one, slip, bound, _mm512_sqrt_pd(_mm512_mask_mov_pd(one, positive, force2)));
  fx = mul(fx, limit), fy = mul(fy, limit), fz = mul(fz, limit);
  gx = _mm512_mask_mul_pd(gx, slip, _mm512_sub_pd(zero, inverse_k_t), fma(d, vtx, fx));
  gy = _mm512_mask_mul_pd(gy, slip, _mm512_sub_pd(zero, inverse_k_t), fma(d, vty, fy));
  gz = _mm512_mask_mul_pd(gz, slip, _mm512_sub_pd(zero, inverse_k_t), fma(d, vtz, fz));
  gx = _mm512_maskz_mov_pd(touching, gx), gy = _mm512_maskz_mov_pd(touching, gy),
  gz = _mm512_maskz_mov_pd(touching, gz);
  fx = _mm512_maskz_mov_pd(touching, fx), fy = _mm512_maskz_mov_pd(touching, fy),
  fz = _mm512_maskz_mov_pd(touching, fz);
  const __m512d cx = fms(ny, fz, mul(nz, fy)), cy = fms(nz, fx, mul(nx, fz)), cz = fms(nx, fy, mul(ny, fx));

  if constexpr (kLedger) {
    const __m512d gap_before = _mm512_loadu_pd(c.gap);
    const __m512d overlap = _mm512_min_pd(g, zero), overlap_before = _mm512_min_pd(gap_before, zero);
    const __m512d mean_repulsion = mul(half, add(_mm512_loadu_pd(c.repulsion), repulsion));
    const __m512d stored_normal =
        mul(mul(half, k_n), fms(overlap, overlap, mul(overlap_before, overlap_before)));
    _mm512_store_pd(out.dissipated_normal,
                    sub(_mm512_sub_pd(zero, mul(mean_repulsion, sub(g, gap_before))), stored_normal));
    const __m512d work = dot3(add(_mm512_loadu_pd(c.ftx), fx), add(_mm512_loadu_pd(c.fty), fy),
                              add(_mm512_loadu_pd(c.ftz), fz), vrx, vry, vrz);
    const __m512d stored_tangential = mul(mul(half, k_t), sub(dot3(gx, gy, gz, gx, gy, gz), length2));
    _mm512_store_pd(out.dissipated_friction,
                    sub(_mm512_sub_pd(zero, mul(mul(half, step), work)), stored_tangential));
  }
  _mm512_store_pd(out.fx, fnma(repulsion, nx, fx));
  _mm512_store_pd(out.fy, fnma(repulsion, ny, fy));
  _mm512_store_pd(out.fz, fnma(repulsion, nz, fz));
  _mm512_store_pd(out.tix, mul(lever_i, cx));
  _mm512_store_pd(out.tiy, mul(lever_i, cy));
  _mm512_store_pd(out.tiz, mul(lever_i, cz));
  _mm512_store_pd(out.tjx, mul(lever_j, cx));
  _mm512_store_pd(out.tjy, mul(lever_j, cy));
  _mm512_store_pd(out.tjz, mul(lever_j, cz));
  _mm512_storeu_pd(c.gtx, gx), _mm512_storeu_pd(c.gty, gy), _mm512_storeu_pd(c.gtz, gz);
  _mm512_storeu_pd(c.ftx, fx), _mm512_storeu_pd(c.fty, fy), _mm512_storeu_pd(c.ftz, fz);
  _mm512_storeu_pd(c.repulsion, repulsion);
  _mm512_storeu_pd(c.gap, g);
  return touching;
}

/// The general kernel (adhesion, rolling resistance) with AVX-512 intrinsics: the formulas of
/// evaluate_pair_chunk_general, eight lanes in one register. tests/dem check it lane by lane against
/// evaluate_contact.
template <bool kAdhesion, bool kRolling, bool kLedger>
inline unsigned evaluate_pair_chunk_general_avx512(const ParticleArrays& p, const PairChunk& c,
                                                   const ContactLaw& law, double dt, ChunkResult& out) {
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0), half = _mm512_set1_pd(0.5);
  const __m512d k_n = _mm512_set1_pd(law.normal_stiffness), k_t = _mm512_set1_pd(law.tangential_stiffness);
  const __m512d mu = _mm512_set1_pd(law.friction), step = _mm512_set1_pd(dt);
  const __m512d inverse_k_t = _mm512_set1_pd(1.0 / law.tangential_stiffness);
  const ChunkGeometry q = chunk_geometry_avx512(p, c.owner, c.partner);
  const __m256i a3 = q.a3, b3 = q.b3;
  auto gather = [](const double* base, __m256i index) { return _mm512_i32gather_pd(index, base, 8); };
  auto mul = [](__m512d u, __m512d w) { return _mm512_mul_pd(u, w); };
  auto add = [](__m512d u, __m512d w) { return _mm512_add_pd(u, w); };
  auto sub = [](__m512d u, __m512d w) { return _mm512_sub_pd(u, w); };
  auto fma = [](__m512d u, __m512d w, __m512d s) { return _mm512_fmadd_pd(u, w, s); };    // u w + s
  auto fms = [](__m512d u, __m512d w, __m512d s) { return _mm512_fmsub_pd(u, w, s); };    // u w - s
  auto fnma = [](__m512d u, __m512d w, __m512d s) { return _mm512_fnmadd_pd(u, w, s); };  // s - u w
  auto dot3 = [&](__m512d ux, __m512d uy, __m512d uz, __m512d wx, __m512d wy, __m512d wz) {
    return fma(ux, wx, fma(uy, wy, mul(uz, wz)));
  };
  // sqrt(a / b) where b > 0, else 0 (the rescale of a history rotated into the tangent plane).
  auto rescale = [&](__m512d a, __m512d b) {
    const __mmask8 positive = _mm512_cmp_pd_mask(b, zero, _CMP_GT_OQ);
    return _mm512_maskz_sqrt_pd(positive, _mm512_div_pd(a, _mm512_mask_mov_pd(one, positive, b)));
  };

  const __m512d dx = q.dx, dy = q.dy, dz = q.dz, r_i = q.r_i, r_j = q.r_j, g = q.g;
  const __m512d inverse = _mm512_div_pd(one, q.dist);
  const __m512d nx = mul(inverse, dx), ny = mul(inverse, dy), nz = mul(inverse, dz);
  const __m512d lever_i = fma(half, g, r_i), lever_j = fma(half, g, r_j);
  const __m512d ax = mul(lever_i, nx), ay = mul(lever_i, ny), az = mul(lever_i, nz);
  const __m512d bx = mul(lever_j, nx), by = mul(lever_j, ny), bz = mul(lever_j, nz);
  const __m512d vx = sub(gather(p.v, a3), gather(p.v, b3));
  const __m512d vy = sub(gather(p.v + 1, a3), gather(p.v + 1, b3));
  const __m512d vz = sub(gather(p.v + 2, a3), gather(p.v + 2, b3));
  const __m512d wix = gather(p.w, a3), wiy = gather(p.w + 1, a3), wiz = gather(p.w + 2, a3);
  const __m512d wjx = gather(p.w, b3), wjy = gather(p.w + 1, b3), wjz = gather(p.w + 2, b3);
  const __m512d vrx = add(add(vx, fms(wiy, az, mul(wiz, ay))), fms(wjy, bz, mul(wjz, by)));
  const __m512d vry = add(add(vy, fms(wiz, ax, mul(wix, az))), fms(wjz, bx, mul(wjx, bz)));
  const __m512d vrz = add(add(vz, fms(wix, ay, mul(wiy, ax))), fms(wjx, by, mul(wjy, bx)));
  const __m512d v_n = dot3(vrx, vry, vrz, nx, ny, nz);
  const __m512d vtx = fnma(v_n, nx, vrx), vty = fnma(v_n, ny, vry), vtz = fnma(v_n, nz, vrz);
  const __mmask8 touching = _mm512_cmp_pd_mask(g, zero, _CMP_LE_OQ);
  const __m512d d = _mm512_loadu_pd(c.damping);
  const __m512d r_eff = _mm512_div_pd(mul(r_i, r_j), add(r_i, r_j));
  const __m512d gap_before = _mm512_loadu_pd(c.gap);

  // Normal law with the tension cut-off.
  const __m512d spring_dashpot = fms(k_n, g, mul(d, v_n));
  const __mmask8 pushing = touching & _mm512_cmp_pd_mask(spring_dashpot, zero, _CMP_LT_OQ);
  const __m512d repulsion = _mm512_maskz_sub_pd(pushing, zero, spring_dashpot);

  // Tangential history.
  const __m512d hx = _mm512_loadu_pd(c.gtx), hy = _mm512_loadu_pd(c.gty), hz = _mm512_loadu_pd(c.gtz);
  const __m512d length2 = dot3(hx, hy, hz, hx, hy, hz);
  const __m512d h_n = dot3(hx, hy, hz, nx, ny, nz);
  const __m512d px = fnma(h_n, nx, hx), py = fnma(h_n, ny, hy), pz = fnma(h_n, nz, hz);
  const __m512d scale = rescale(length2, dot3(px, py, pz, px, py, pz));
  __m512d gx = fma(scale, px, mul(step, vtx)), gy = fma(scale, py, mul(step, vty)),
          gz = fma(scale, pz, mul(step, vtz));
  __m512d fx = _mm512_sub_pd(zero, fma(k_t, gx, mul(d, vtx)));
  __m512d fy = _mm512_sub_pd(zero, fma(k_t, gy, mul(d, vty)));
  __m512d fz = _mm512_sub_pd(zero, fma(k_t, gz, mul(d, vtz)));
  const __m512d force2 = dot3(fx, fy, fz, fx, fy, fz);
  const __m512d bound = mul(mu, repulsion);
  const __mmask8 slip = _mm512_cmp_pd_mask(force2, mul(bound, bound), _CMP_GT_OQ);
  const __mmask8 positive = _mm512_cmp_pd_mask(force2, zero, _CMP_GT_OQ);
  const __m512d limit =
      _mm512_mask_div_pd(one, slip, bound, _mm512_sqrt_pd(_mm512_mask_mov_pd(one, positive, force2)));
  fx = mul(fx, limit), fy = mul(fy, limit), fz = mul(fz, limit);
  gx = _mm512_mask_mul_pd(gx, slip, _mm512_sub_pd(zero, inverse_k_t), fma(d, vtx, fx));
  gy = _mm512_mask_mul_pd(gy, slip, _mm512_sub_pd(zero, inverse_k_t), fma(d, vty, fy));
  gz = _mm512_mask_mul_pd(gz, slip, _mm512_sub_pd(zero, inverse_k_t), fma(d, vtz, fz));
  gx = _mm512_maskz_mov_pd(touching, gx), gy = _mm512_maskz_mov_pd(touching, gy),
  gz = _mm512_maskz_mov_pd(touching, gz);
  fx = _mm512_maskz_mov_pd(touching, fx), fy = _mm512_maskz_mov_pd(touching, fy),
  fz = _mm512_maskz_mov_pd(touching, fz);
  const __m512d cx = fms(ny, fz, mul(nz, fy)), cy = fms(nz, fx, mul(nx, fz)), cz = fms(nx, fy, mul(ny, fx));
  __m512d tix = mul(lever_i, cx), tiy = mul(lever_i, cy), tiz = mul(lever_i, cz);
  __m512d tjx = mul(lever_j, cx), tjy = mul(lever_j, cy), tjz = mul(lever_j, cz);

  // Rolling resistance: the spring-dashpot on theta_R, driven by the tangential part of the relative spin.
  [[maybe_unused]] __m512d dissipated_rolling = zero;
  if constexpr (kRolling) {
    const __m512d mu_r = _mm512_set1_pd(law.rolling_friction);
    const __m512d sx = sub(wix, wjx), sy = sub(wiy, wjy), sz = sub(wiz, wjz);
    const __m512d qx = _mm512_loadu_pd(c.rax), qy = _mm512_loadu_pd(c.ray), qz = _mm512_loadu_pd(c.raz);
    const __m512d mbx = _mm512_loadu_pd(c.rmx), mby = _mm512_loadu_pd(c.rmy), mbz = _mm512_loadu_pd(c.rmz);
    const __m512d angle2 = dot3(qx, qy, qz, qx, qy, qz);
    const __m512d q_n = dot3(qx, qy, qz, nx, ny, nz);
    const __m512d ux = fnma(q_n, nx, qx), uy = fnma(q_n, ny, qy), uz = fnma(q_n, nz, qz);
    const __m512d angle_scale = rescale(angle2, dot3(ux, uy, uz, ux, uy, uz));
    const __m512d s_n = dot3(sx, sy, sz, nx, ny, nz);
    const __m512d stx = fnma(s_n, nx, sx), sty = fnma(s_n, ny, sy), stz = fnma(s_n, nz, sz);
    const __m512d r2 = mul(r_eff, r_eff);
    const __m512d k_r = mul(k_t, r2), d_r = mul(d, r2);
    __m512d rx = fma(angle_scale, ux, mul(step, stx)), ry = fma(angle_scale, uy, mul(step, sty)),
            rz = fma(angle_scale, uz, mul(step, stz));
    __m512d mx = _mm512_sub_pd(zero, fma(k_r, rx, mul(d_r, stx)));
    __m512d my = _mm512_sub_pd(zero, fma(k_r, ry, mul(d_r, sty)));
    __m512d mz = _mm512_sub_pd(zero, fma(k_r, rz, mul(d_r, stz)));
    const __m512d m2 = dot3(mx, my, mz, mx, my, mz);
    const __m512d m_bound = mul(mul(mu_r, r_eff), repulsion);
    const __mmask8 roll_slip = _mm512_cmp_pd_mask(m2, mul(m_bound, m_bound), _CMP_GT_OQ);
    const __mmask8 m_positive = _mm512_cmp_pd_mask(m2, zero, _CMP_GT_OQ);
    const __m512d m_limit =
        _mm512_mask_div_pd(one, roll_slip, m_bound, _mm512_sqrt_pd(_mm512_mask_mov_pd(one, m_positive, m2)));
    mx = mul(mx, m_limit), my = mul(my, m_limit), mz = mul(mz, m_limit);
    const __m512d minus_inverse_k_r = _mm512_sub_pd(zero, _mm512_div_pd(inverse_k_t, r2));
    rx = _mm512_mask_mul_pd(rx, roll_slip, minus_inverse_k_r, fma(d_r, stx, mx));
    ry = _mm512_mask_mul_pd(ry, roll_slip, minus_inverse_k_r, fma(d_r, sty, my));
    rz = _mm512_mask_mul_pd(rz, roll_slip, minus_inverse_k_r, fma(d_r, stz, mz));
    rx = _mm512_maskz_mov_pd(touching, rx), ry = _mm512_maskz_mov_pd(touching, ry),
    rz = _mm512_maskz_mov_pd(touching, rz);
    mx = _mm512_maskz_mov_pd(touching, mx), my = _mm512_maskz_mov_pd(touching, my),
    mz = _mm512_maskz_mov_pd(touching, mz);
    tix = add(tix, mx), tiy = add(tiy, my), tiz = add(tiz, mz);
    tjx = sub(tjx, mx), tjy = sub(tjy, my), tjz = sub(tjz, mz);
    _mm512_storeu_pd(c.rax, rx), _mm512_storeu_pd(c.ray, ry), _mm512_storeu_pd(c.raz, rz);
    _mm512_storeu_pd(c.rmx, mx), _mm512_storeu_pd(c.rmy, my), _mm512_storeu_pd(c.rmz, mz);
    if constexpr (kLedger) {
      const __m512d work = dot3(add(mbx, mx), add(mby, my), add(mbz, mz), sx, sy, sz);
      const __m512d stored = mul(mul(half, k_r), sub(dot3(rx, ry, rz, rx, ry, rz), angle2));
      dissipated_rolling = sub(_mm512_sub_pd(zero, mul(mul(half, step), work)), stored);
    }
  }

  // Adhesion: engaged by a touch, released at the end of the range; F_po (1 - g / d_adh) in the tail.
  __m512d attraction = zero;
  __mmask8 engaged = 0;
  [[maybe_unused]] __m512d dissipated_adhesion = zero;
  if constexpr (kAdhesion) {
    const __m512d d_adh = _mm512_set1_pd(law.adhesion_distance);
    const __m512d inverse_d_adh = _mm512_set1_pd(1.0 / law.adhesion_distance);
    __mmask8 engaged_before = 0;
    for (int l = 0; l < kPairLanes; ++l)
      engaged_before |= static_cast<__mmask8>((c.engaged[l] != 0 ? 1u : 0u) << l);
    engaged = touching | (engaged_before & _mm512_cmp_pd_mask(g, d_adh, _CMP_LT_OQ));
    const __m512d pull_off = mul(_mm512_set1_pd(4.0 * 3.14159265358979323846 * law.surface_energy), r_eff);
    // F_po (1 - tail / d_adh) and F_po (tail - tail^2 / (2 d_adh)) for tail = min(gap, d_adh) > 0; F_po and
    // F_po gap in contact; zero when not engaged.
    auto state = [&](__m512d gap, __mmask8 on, __m512d& force, __m512d& potential) {
      const __mmask8 in_contact = _mm512_cmp_pd_mask(gap, zero, _CMP_LE_OQ);
      const __m512d tail = _mm512_min_pd(gap, d_adh);
      const __m512d tail_force = mul(pull_off, fnma(tail, inverse_d_adh, one));
      const __m512d tail_potential = mul(pull_off, fnma(mul(half, mul(tail, tail)), inverse_d_adh, tail));
      force = _mm512_maskz_mov_pd(on, _mm512_mask_mov_pd(tail_force, in_contact, pull_off));
      potential = _mm512_maskz_mov_pd(on, _mm512_mask_mov_pd(tail_potential, in_contact, mul(pull_off, gap)));
    };
    __m512d potential;
    state(g, engaged, attraction, potential);
    if constexpr (kLedger) {
      __m512d attraction_before, potential_before;
      state(gap_before, engaged_before, attraction_before, potential_before);
      dissipated_adhesion = sub(mul(mul(half, add(attraction_before, attraction)), sub(g, gap_before)),
                                sub(potential, potential_before));
    }
    for (int l = 0; l < kPairLanes; ++l) c.engaged[l] = static_cast<std::uint8_t>((engaged >> l) & 1u);
  }

  if constexpr (kLedger) {
    const __m512d overlap = _mm512_min_pd(g, zero), overlap_before = _mm512_min_pd(gap_before, zero);
    const __m512d mean_repulsion = mul(half, add(_mm512_loadu_pd(c.repulsion), repulsion));
    const __m512d stored_normal =
        mul(mul(half, k_n), fms(overlap, overlap, mul(overlap_before, overlap_before)));
    _mm512_store_pd(out.dissipated_normal,
                    sub(_mm512_sub_pd(zero, mul(mean_repulsion, sub(g, gap_before))), stored_normal));
    const __m512d work = dot3(add(_mm512_loadu_pd(c.ftx), fx), add(_mm512_loadu_pd(c.fty), fy),
                              add(_mm512_loadu_pd(c.ftz), fz), vrx, vry, vrz);
    const __m512d stored_tangential = mul(mul(half, k_t), sub(dot3(gx, gy, gz, gx, gy, gz), length2));
    _mm512_store_pd(out.dissipated_friction,
                    sub(_mm512_sub_pd(zero, mul(mul(half, step), work)), stored_tangential));
    if constexpr (kRolling) _mm512_store_pd(out.dissipated_rolling, dissipated_rolling);
    if constexpr (kAdhesion) _mm512_store_pd(out.dissipated_adhesion, dissipated_adhesion);
  }
  const __m512d normal_force = sub(attraction, repulsion);
  _mm512_store_pd(out.fx, fma(normal_force, nx, fx));
  _mm512_store_pd(out.fy, fma(normal_force, ny, fy));
  _mm512_store_pd(out.fz, fma(normal_force, nz, fz));
  _mm512_store_pd(out.tix, tix), _mm512_store_pd(out.tiy, tiy), _mm512_store_pd(out.tiz, tiz);
  _mm512_store_pd(out.tjx, tjx), _mm512_store_pd(out.tjy, tjy), _mm512_store_pd(out.tjz, tjz);
  _mm512_storeu_pd(c.gtx, gx), _mm512_storeu_pd(c.gty, gy), _mm512_storeu_pd(c.gtz, gz);
  _mm512_storeu_pd(c.ftx, fx), _mm512_storeu_pd(c.fty, fy), _mm512_storeu_pd(c.ftz, fz);
  _mm512_storeu_pd(c.repulsion, repulsion);
  _mm512_storeu_pd(c.gap, g);
  return touching | engaged;
}

/// For a chunk of pairs that were apart at the list build: when all eight are apart now and were apart at
/// the last step, stores their gaps (chunk_geometry_avx512, as evaluate_pair_chunk_avx512 computes them) and
/// returns true. Such pairs have no force, no history and no dissipation, so this is all that the full
/// kernel would do. Returns false and stores nothing otherwise.
inline bool skip_apart_chunk_avx512(const ParticleArrays& p, const Index* owner, const Index* partner,
                                    double* gap) {
  const __m512d g = chunk_geometry_avx512(p, owner, partner).g;
  const __m512d zero = _mm512_setzero_pd();
  const __mmask8 live =
      _mm512_cmp_pd_mask(g, zero, _CMP_LE_OQ) | _mm512_cmp_pd_mask(_mm512_loadu_pd(gap), zero, _CMP_LE_OQ);
  if (live != 0) return false;
  _mm512_storeu_pd(gap, g);
  return true;
}
#pragma GCC diagnostic pop
#endif

/// skip_apart_chunk_avx512 where the build has AVX-512; the portable build always runs the full kernel.
inline bool skip_apart_chunk(const ParticleArrays& p, const Index* owner, const Index* partner, double* gap) {
#if PDAMP_PAIR_KERNEL_AVX512
  return skip_apart_chunk_avx512(p, owner, partner, gap);
#else
  (void)p, (void)owner, (void)partner, (void)gap;
  return false;
#endif
}

/// The general kernel the engine uses: the AVX-512 form where the build has it, the portable form otherwise.
template <bool kAdhesion, bool kRolling, bool kLedger>
inline unsigned evaluate_pair_chunk_any(const ParticleArrays& p, const PairChunk& c, const ContactLaw& law,
                                        double dt, ChunkResult& out) {
#if PDAMP_PAIR_KERNEL_AVX512
  return evaluate_pair_chunk_general_avx512<kAdhesion, kRolling, kLedger>(p, c, law, dt, out);
#else
  return evaluate_pair_chunk_general<kAdhesion, kRolling, kLedger>(p, c, law, dt, out);
#endif
}

/// The kernel the engine uses: the AVX-512 form where the build has it, the portable form otherwise.
/// Returns the touching lanes as a bit mask (bit l for lane l); the other lanes have zero force and torque.
template <bool kLedger>
inline unsigned evaluate_pair_chunk(const ParticleArrays& p, const PairChunk& c, const ContactLaw& law,
                                    double dt, ChunkResult& out) {
#if PDAMP_PAIR_KERNEL_AVX512
  return evaluate_pair_chunk_avx512<kLedger>(p, c, law, dt, out);
#else
  return evaluate_pair_chunk_portable<kLedger>(p, c, law, dt, out);
#endif
}

}  // namespace pdamp::dem
