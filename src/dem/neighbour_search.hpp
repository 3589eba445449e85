#pragma once
// Neighbour search: a uniform cell grid bins the particles, and a Verlet half list (pairs i < j within
// r_i + r_j + margin) is stored in CSR form. The list is rebuilt by its owner only when some particle has
// moved more than half the skin since the last build. The grid spans the particles' bounding box, so a later
// domain decomposition can build it over its own sub-domain plus ghosts.
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"
#include "dem/particles.hpp"

namespace pdamp::dem {

/// Half neighbour list in CSR form: the partners of i are partners[offsets[i] .. offsets[i+1]), all > i and
/// in ascending order.
struct PairList {
  std::vector<std::uint32_t> offsets;
  std::vector<Index> partners;

  std::size_t n_pairs() const { return partners.size(); }
  Index n_rows() const { return offsets.empty() ? 0 : static_cast<Index>(offsets.size() - 1); }
};

/// Builds the half list of all pairs with |x_i - x_j| < r_i + r_j + margin, using a cell grid with cells no
/// smaller than 2 max(r) + margin. Rows are built in fixed blocks, so the list does not depend on n_threads.
void build_pair_list(const std::vector<Vec3>& position, const std::vector<double>& radius, double margin,
                     int n_threads, PairList& list);

/// A spatial ordering of the particles: sorted by cell of a grid with cells of at least 2 max(r) + margin,
/// the slab axis (the longest extent) varying slowest. Consecutive cell layers along that axis form slabs, so
/// that after reordering, every pair (i < j) of the half list has j in i's slab or the next one. Work on even
/// slabs and then odd slabs can thus run in parallel without write conflicts, in a fixed order.
struct SpatialOrder {
  std::vector<Index> order;                 ///< new index k holds the particle at old index order[k]
  std::vector<std::uint32_t> slab_offsets;  ///< slab s holds new indices [slab_offsets[s], slab_offsets[s+1])
  int slab_axis = 2;
};

/// `min_slab_particles` sets how thick slabs are at least, on average (work granularity).
SpatialOrder spatial_order(const std::vector<Vec3>& position, const std::vector<double>& radius,
                           double margin, std::size_t min_slab_particles = 64);

/// Where block k of n (0 <= k <= n) of the slabs starts: the even slab (or the last slab's end) whose prefix
/// of the work (`work_prefix`, one more entry than slabs, non-decreasing) lies closest to k/n of the total,
/// so that blocks of whole slab pairs carry about equal work. Boundary 0 is 0 and boundary n the number of
/// slabs; the boundaries do not decrease with k.
std::size_t balanced_slab_boundary(const std::vector<double>& work_prefix, int k, int n);

/// Where thread k of n (0 <= k <= n) starts in one phase (parity 0: the even slabs, 1: the odd ones): the
/// slab of that parity (or the number of slabs, for k = n) whose prefix of that phase's work (`work_prefix`
/// as above, over the phase's slabs only) lies closest to k/n of the phase's total. The slabs of one phase
/// never write to the same particle, so any split of them gives the same results; splitting each phase by its
/// own work balances the threads within every phase, where one split for both phases balances only their sum.
std::size_t phase_slab_boundary(const std::vector<double>& work_prefix, int parity, int k, int n);

/// Reference: the same list by testing every pair, O(n^2).
PairList build_pair_list_brute_force(const std::vector<Vec3>& position, const std::vector<double>& radius,
                                     double margin);

}  // namespace pdamp::dem
