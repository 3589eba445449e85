#include "dem/neighbour_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace pdamp::dem {
namespace {

constexpr Index kRowBlock = 1024;

struct CellGrid {
  Vec3 origin;
  double cell_size = 1.0;
  int dims[3] = {1, 1, 1};
  std::vector<std::uint32_t> cell_start;  // CSR over cells
  std::vector<Index> cell_particles;
  std::vector<std::uint32_t> cell_of;

  int coordinate(double value, int axis) const {
    const int c = static_cast<int>(std::floor((value - origin[axis]) / cell_size));
    return std::clamp(c, 0, dims[axis] - 1);
  }
  std::uint32_t linear(int cx, int cy, int cz) const {
    return static_cast<std::uint32_t>((cz * dims[1] + cy) * dims[0] + cx);
  }
};

void bin_particles(const std::vector<Vec3>& position, double min_cell_size, CellGrid& grid) {
  const std::size_t n = position.size();
  Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
          std::numeric_limits<double>::max()};
  Vec3 hi = -lo;
  for (const Vec3& x : position) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], x[k]);
      hi[k] = std::max(hi[k], x[k]);
    }
  }
  // Cap the cell count near the particle count: a stray particle far away must not blow up the grid.
  double h = min_cell_size;
  const double max_cells = std::max<double>(64.0, 4.0 * static_cast<double>(n));
  for (;;) {
    double cells = 1.0;
    for (int k = 0; k < 3; ++k) cells *= std::floor((hi[k] - lo[k]) / h) + 1.0;
    if (cells <= max_cells) break;
    h *= 1.25;
  }
  grid.origin = lo;
  grid.cell_size = h;
  for (int k = 0; k < 3; ++k) grid.dims[k] = static_cast<int>(std::floor((hi[k] - lo[k]) / h)) + 1;
  const std::size_t n_cells = static_cast<std::size_t>(grid.dims[0]) * grid.dims[1] * grid.dims[2];

  grid.cell_of.resize(n);
  grid.cell_start.assign(n_cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = position[i];
    const std::uint32_t c =
        grid.linear(grid.coordinate(x.x, 0), grid.coordinate(x.y, 1), grid.coordinate(x.z, 2));
    grid.cell_of[i] = c;
    ++grid.cell_start[c + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) grid.cell_start[c + 1] += grid.cell_start[c];
  grid.cell_particles.resize(n);
  std::vector<std::uint32_t> fill(grid.cell_start.begin(), grid.cell_start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) grid.cell_particles[fill[grid.cell_of[i]]++] = static_cast<Index>(i);
}

}  // namespace

void build_pair_list(const std::vector<Vec3>& position, const std::vector<double>& radius, double margin,
                     int n_threads, PairList& list) {
  const Index n = static_cast<Index>(position.size());
  list.offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  list.partners.clear();
  if (n == 0) return;
  const double r_max = *std::max_element(radius.begin(), radius.end());
  CellGrid grid;
  bin_particles(position, 2.0 * r_max + margin, grid);

  const Index n_blocks = (n + kRowBlock - 1) / kRowBlock;
  std::vector<std::vector<Index>> block_partners(n_blocks);
#pragma omp parallel for schedule(dynamic, 1) num_threads(n_threads)
  for (Index b = 0; b < n_blocks; ++b) {
    std::vector<Index>& out = block_partners[b];
    out.clear();
    const Index begin = b * kRowBlock;
    const Index end = std::min(n, begin + kRowBlock);
    for (Index i = begin; i < end; ++i) {
      const Vec3 xi = position[i];
      const double ri = radius[i] + margin;
      const int cx = grid.coordinate(xi.x, 0), cy = grid.coordinate(xi.y, 1), cz = grid.coordinate(xi.z, 2);
      const std::size_t row_begin = out.size();
      for (int z = std::max(cz - 1, 0); z <= std::min(cz + 1, grid.dims[2] - 1); ++z) {
        for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, grid.dims[1] - 1); ++y) {
          for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, grid.dims[0] - 1); ++x) {
            const std::uint32_t c = grid.linear(x, y, z);
            for (std::uint32_t s = grid.cell_start[c]; s < grid.cell_start[c + 1]; ++s) {
              const Index j = grid.cell_particles[s];
              if (j <= i) continue;
              const double reach = ri + radius[j];
              if (norm2(position[j] - xi) < reach * reach) out.push_back(j);
            }
          }
        }
      }
      std::sort(out.begin() + static_cast<std::ptrdiff_t>(row_begin), out.end());
      list.offsets[i + 1] = static_cast<std::uint32_t>(out.size() - row_begin);
    }
  }
  for (Index i = 0; i < n; ++i) list.offsets[i + 1] += list.offsets[i];
  list.partners.resize(list.offsets[n]);
  for (Index b = 0; b < n_blocks; ++b) {
    std::copy(block_partners[b].begin(), block_partners[b].end(),
              list.partners.begin() + list.offsets[b * kRowBlock]);
  }
}

SpatialOrder spatial_order(const std::vector<Vec3>& position, const std::vector<double>& radius,
                           double margin, std::size_t min_slab_particles) {
  SpatialOrder result;
  const std::size_t n = position.size();
  result.order.resize(n);
  if (n == 0) {
    result.slab_offsets = {0, 0};
    return result;
  }
  const double r_max = *std::max_element(radius.begin(), radius.end());
  CellGrid grid;
  bin_particles(position, 2.0 * r_max + margin, grid);
  int axis = 0;
  for (int k = 1; k < 3; ++k) {
    if (grid.dims[k] > grid.dims[axis]) axis = k;
  }
  result.slab_axis = axis;
  const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
  // Key: layer along the slab axis first, then the other two cell coordinates.
  const std::size_t layers = static_cast<std::size_t>(grid.dims[axis]);
  const std::size_t per_layer = static_cast<std::size_t>(grid.dims[a1]) * grid.dims[a2];
  std::vector<std::uint64_t> key(n);
  std::vector<std::uint32_t> layer_count(layers, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = position[i];
    const std::uint64_t layer = static_cast<std::uint64_t>(grid.coordinate(x[axis], axis));
    const std::uint64_t c1 = static_cast<std::uint64_t>(grid.coordinate(x[a1], a1));
    const std::uint64_t c2 = static_cast<std::uint64_t>(grid.coordinate(x[a2], a2));
    key[i] = (layer * per_layer + c2 * grid.dims[a1] + c1);
    ++layer_count[layer];
  }
  std::iota(result.order.begin(), result.order.end(), Index{0});
  std::stable_sort(result.order.begin(), result.order.end(),
                   [&key](Index a, Index b) { return key[a] < key[b]; });
  // Group whole layers into slabs of at least min_slab_particles on average.
  const std::size_t layers_per_slab = std::max<std::size_t>(1, (min_slab_particles * layers + n - 1) / n);
  result.slab_offsets = {0};
  std::uint32_t filled = 0;
  for (std::size_t layer = 0; layer < layers; ++layer) {
    filled += layer_count[layer];
    if ((layer + 1) % layers_per_slab == 0 || layer + 1 == layers) result.slab_offsets.push_back(filled);
  }
  return result;
}

std::size_t balanced_slab_boundary(const std::vector<double>& work_prefix, int k, int n) {
  const std::size_t slabs = work_prefix.size() - 1;
  if (k <= 0) return 0;
  if (k >= n) return slabs;
  const double target = work_prefix.back() * static_cast<double>(k) / static_cast<double>(n);
  // The first slab boundary at or above the target, then the even boundaries on either side of it.
  const auto at = std::lower_bound(work_prefix.begin(), work_prefix.end(), target);
  const std::size_t b = static_cast<std::size_t>(at - work_prefix.begin());
  const std::size_t below = std::min(b - b % 2, slabs), above = std::min(b + b % 2, slabs);
  return target - work_prefix[below] <= work_prefix[above] - target ? below : above;
}

std::size_t phase_slab_boundary(const std::vector<double>& work_prefix, int parity, int k, int n) {
  const std::size_t slabs = work_prefix.size() - 1;
  const auto first = static_cast<std::size_t>(parity);
  if (k <= 0) return std::min(first, slabs);
  if (k >= n) return slabs;
  double total = 0.0;
  for (std::size_t s = first; s < slabs; s += 2) total += work_prefix[s + 1] - work_prefix[s];
  const double target = total * static_cast<double>(k) / static_cast<double>(n);
  // Walk the phase's slabs; stop at the boundary (before slab s) nearest the target.
  double before = 0.0;
  for (std::size_t s = first; s < slabs; s += 2) {
    const double after = before + (work_prefix[s + 1] - work_prefix[s]);
    if (after >= target) return target - before <= after - target ? s : std::min(s + 2, slabs);
    before = after;
  }
  return slabs;
}

PairList build_pair_list_brute_force(const std::vector<Vec3>& position, const std::vector<double>& radius,
                                     double margin) {
  const Index n = static_cast<Index>(position.size());
  PairList list;
  list.offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  for (Index i = 0; i < n; ++i) {
    for (Index j = i + 1; j < n; ++j) {
      const double reach = radius[i] + radius[j] + margin;
      if (norm2(position[j] - position[i]) < reach * reach) list.partners.push_back(j);
    }
    list.offsets[i + 1] = static_cast<std::uint32_t>(list.partners.size());
  }
  return list;
}

}  // namespace pdamp::dem
