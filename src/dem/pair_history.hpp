#pragma once
// The contact histories of the neighbour pairs, one column per component (structure of arrays), indexed by
// the engine's evaluation order of the pairs (DemSystem: per slab, the pairs touching at the list build
// first). The SIMD pair kernel (contact_batch.hpp) loads and stores eight consecutive pairs per column at
// once; the scalar reference kernel goes through get() and set(). Every pair's gap is kept up to date at
// every step, touching or not (the SIMD kernel stores it for all pairs, a list build sets it for the pairs
// it adds).
#include <array>
#include <cstdint>
#include <vector>

#include "dem/contact_law.hpp"

namespace pdamp::dem {

struct PairHistoryColumns {
  std::vector<double> gtx, gty, gtz;  ///< g_T
  std::vector<double> ftx, fty, ftz;  ///< f_CT at the last evaluation
  std::vector<double> repulsion, gap;
  std::vector<std::uint8_t> engaged;
  // "Touching at the last evaluation" is gap <= 0, as evaluate_contact defines it, so it needs no column.
  // With rolling resistance only (empty otherwise): theta_R and m_R.
  std::vector<double> rax, ray, raz, rmx, rmy, rmz;

  std::size_t size() const { return gap.size(); }
  bool has_rolling() const { return rolling_; }
  static constexpr int kDoubleColumns = 8;
  static constexpr int kRollingColumns = 6;
  /// The double columns, in one fixed order (for code that treats them alike).
  std::array<std::vector<double>*, kDoubleColumns> doubles() {
    return {&gtx, &gty, &gtz, &ftx, &fty, &ftz, &repulsion, &gap};
  }
  std::array<std::vector<double>*, kRollingColumns> rolling_doubles() {
    return {&rax, &ray, &raz, &rmx, &rmy, &rmz};
  }
  /// Resizes to n pairs, all cleared; the rolling columns too when `with_rolling`.
  void assign(std::size_t n, bool with_rolling = false) {
    for (auto* c : doubles()) c->assign(n, 0.0);
    engaged.assign(n, 0);
    rolling_ = with_rolling;
    for (auto* c : rolling_doubles()) {
      if (with_rolling) {
        c->assign(n, 0.0);
      } else {
        c->clear();
      }
    }
  }
  /// Marks the rolling columns as in use (their sizes set by the caller) or not.
  void set_rolling_flag(bool on) { rolling_ = on; }
  /// Every column and the rolling flag (core/archive.hpp).
  template <class Archive>
  void archive_state(Archive& a) {
    a("pairs.gtx", gtx), a("pairs.gty", gty), a("pairs.gtz", gtz);
    a("pairs.ftx", ftx), a("pairs.fty", fty), a("pairs.ftz", ftz);
    a("pairs.repulsion", repulsion), a("pairs.gap", gap), a("pairs.engaged", engaged);
    a("pairs.rax", rax), a("pairs.ray", ray), a("pairs.raz", raz);
    a("pairs.rmx", rmx), a("pairs.rmy", rmy), a("pairs.rmz", rmz);
    a("pairs.rolling", rolling_);
  }
  RollingHistory get_rolling(std::size_t k) const {
    return {{rax[k], ray[k], raz[k]}, {rmx[k], rmy[k], rmz[k]}};
  }
  void set_rolling(std::size_t k, const RollingHistory& h) {
    rax[k] = h.angle.x, ray[k] = h.angle.y, raz[k] = h.angle.z;
    rmx[k] = h.torque.x, rmy[k] = h.torque.y, rmz[k] = h.torque.z;
  }
  bool touching(std::size_t k) const { return gap[k] <= 0.0; }
  bool active(std::size_t k) const { return touching(k) || engaged[k] != 0; }
  ContactHistory get(std::size_t k) const {
    ContactHistory h;
    h.tangential = {gtx[k], gty[k], gtz[k]};
    h.tangential_force = {ftx[k], fty[k], ftz[k]};
    h.repulsion = repulsion[k];
    h.gap = gap[k];
    h.touching = touching(k) ? 1 : 0;
    h.engaged = engaged[k];
    return h;
  }
  /// Stores h; its touching flag is implied by its gap (evaluate_contact sets both from g_N).
  void set(std::size_t k, const ContactHistory& h) {
    gtx[k] = h.tangential.x, gty[k] = h.tangential.y, gtz[k] = h.tangential.z;
    ftx[k] = h.tangential_force.x, fty[k] = h.tangential_force.y, ftz[k] = h.tangential_force.z;
    repulsion[k] = h.repulsion;
    gap[k] = h.gap;
    engaged[k] = h.engaged;
  }

 private:
  bool rolling_ = false;
};

}  // namespace pdamp::dem
