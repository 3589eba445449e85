#include "dem/decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace pdamp::dem {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double& at(Vec3& v, int axis) {
  return axis == 0 ? v.x : (axis == 1 ? v.y : v.z);
}
double at(const Vec3& v, int axis) {
  return axis == 0 ? v.x : (axis == 1 ? v.y : v.z);
}

/// The bounded part of `box` (its faces at infinity moved to those of `bounds`).
Box clipped(const Box& box, const Box& bounds) {
  Box b = box;
  for (int a = 0; a < 3; ++a) {
    at(b.lo, a) = std::max(at(b.lo, a), at(bounds.lo, a));
    at(b.hi, a) = std::min(at(b.hi, a), at(bounds.hi, a));
  }
  return b;
}

/// For each target count, the smallest coordinate in [lo, hi] (to 1e-12 of hi - lo) below which at least that
/// many of the particles in `within` lie: a bisection of all brackets at once, one counting call per halving.
std::vector<double> cuts_at_counts(const Box& within, int axis, double lo, double hi,
                                   const std::vector<double>& targets, const CountBelow& count_below) {
  std::vector<double> below(targets.size(), lo), above(targets.size(), hi), middle(targets.size());
  const double resolution = 1e-12 * std::max(hi - lo, 1e-300);
  for (int iteration = 0; iteration < 200; ++iteration) {
    bool narrow = true;
    for (std::size_t k = 0; k < targets.size(); ++k) {
      middle[k] = 0.5 * (below[k] + above[k]);
      narrow = narrow && above[k] - below[k] <= resolution;
    }
    if (narrow) break;
    const std::vector<double> counts = count_below(within, axis, middle);
    for (std::size_t k = 0; k < targets.size(); ++k) {
      (counts[k] >= targets[k] ? above[k] : below[k]) = middle[k];
    }
  }
  return above;
}

}  // namespace

Box unbounded_box() {
  return Box{Vec3{-kInf, -kInf, -kInf}, Vec3{kInf, kInf, kInf}};
}

double distance(const Box& box, const Vec3& x) {
  double d2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double d = std::max({at(box.lo, a) - at(x, a), 0.0, at(x, a) - at(box.hi, a)});
    d2 += d * d;
  }
  return std::sqrt(d2);
}

Decomposition::Decomposition() : boxes_{unbounded_box()} {}

Decomposition Decomposition::slabs(int axis, const std::vector<double>& cuts) {
  PDAMP_REQUIRE(axis >= 0 && axis < 3, "Decomposition::slabs: axis {} is not 0, 1 or 2", axis);
  PDAMP_REQUIRE(std::is_sorted(cuts.begin(), cuts.end()), "Decomposition::slabs: the cuts are not ascending");
  Decomposition d;
  d.layout_ = Layout::kSlabs;
  d.axis_ = axis;
  d.cuts_ = cuts;
  d.boxes_.assign(cuts.size() + 1, unbounded_box());
  for (std::size_t r = 0; r < d.boxes_.size(); ++r) {
    if (r > 0) at(d.boxes_[r].lo, axis) = cuts[r - 1];
    if (r < cuts.size()) at(d.boxes_[r].hi, axis) = cuts[r];
  }
  return d;
}

Decomposition Decomposition::balanced_slabs(const Box& bounds, int axis, int n_ranks,
                                            const CountBelow& count_below) {
  PDAMP_REQUIRE(n_ranks >= 1, "Decomposition::balanced_slabs: {} ranks", n_ranks);
  const Box all = unbounded_box();
  const double n = count_below(all, axis, {kInf})[0];
  std::vector<double> targets;
  for (int k = 1; k < n_ranks; ++k) targets.push_back(std::round(n * k / n_ranks));
  return slabs(axis,
               cuts_at_counts(all, axis, at(bounds.lo, axis), at(bounds.hi, axis), targets, count_below));
}

Decomposition Decomposition::balanced_bisection(const Box& bounds, int n_ranks,
                                                const CountBelow& count_below) {
  PDAMP_REQUIRE(n_ranks >= 1, "Decomposition::balanced_bisection: {} ranks", n_ranks);
  Decomposition d;
  d.layout_ = Layout::kBisection;
  d.boxes_.assign(n_ranks, unbounded_box());
  // Depth first: node, its box, and the ranks [first, first + count) it shares out.
  struct Pending {
    int node;
    Box box;
    int first, count;
  };
  d.nodes_.push_back(Node{});
  std::vector<Pending> stack{{0, unbounded_box(), 0, n_ranks}};
  while (!stack.empty()) {
    const Pending p = stack.back();
    stack.pop_back();
    if (p.count == 1) {
      d.nodes_[p.node].rank = p.first;
      d.boxes_[p.first] = p.box;
      continue;
    }
    const Box extent = clipped(p.box, bounds);
    int axis = 0;
    for (int a = 1; a < 3; ++a) {
      if (at(extent.hi, a) - at(extent.lo, a) > at(extent.hi, axis) - at(extent.lo, axis)) axis = a;
    }
    const int n_below = p.count / 2;
    const double n = count_below(p.box, axis, {kInf})[0];
    const double target = std::round(n * n_below / p.count);
    const double cut =
        cuts_at_counts(p.box, axis, at(extent.lo, axis), at(extent.hi, axis), {target}, count_below)[0];
    Box box_below = p.box, box_above = p.box;
    at(box_below.hi, axis) = cut;
    at(box_above.lo, axis) = cut;
    const int below = static_cast<int>(d.nodes_.size()), above = below + 1;
    d.nodes_.push_back(Node{});
    d.nodes_.push_back(Node{});
    Node& node = d.nodes_[p.node];
    node.axis = axis, node.cut = cut, node.below = below, node.above = above;
    stack.push_back({above, box_above, p.first + n_below, p.count - n_below});
    stack.push_back({below, box_below, p.first, n_below});
  }
  return d;
}

int Decomposition::owner(const Vec3& x) const {
  if (layout_ == Layout::kSlabs) {
    return static_cast<int>(std::upper_bound(cuts_.begin(), cuts_.end(), at(x, axis_)) - cuts_.begin());
  }
  int node = 0;
  while (nodes_[node].axis >= 0)
    node = at(x, nodes_[node].axis) < nodes_[node].cut ? nodes_[node].below : nodes_[node].above;
  return nodes_[node].rank;
}

void Decomposition::ghost_ranks(const Vec3& x, double halo, std::vector<int>& ranks) const {
  ranks.clear();
  const int own = owner(x);
  if (layout_ == Layout::kSlabs) {
    // Only the slabs between those of x - halo and x + halo can lie within reach; one more on each side
    // settles a point exactly at a cut by the distance itself.
    Vec3 low = x, high = x;
    at(low, axis_) -= halo;
    at(high, axis_) += halo;
    const int first = std::max(owner(low) - 1, 0), last = std::min(owner(high) + 1, n_ranks() - 1);
    for (int r = first; r <= last; ++r) {
      if (r != own && distance(boxes_[r], x) <= halo) ranks.push_back(r);
    }
    return;
  }
  if (!nodes_.empty()) ghosts_below(0, unbounded_box(), x, halo, own, ranks);
  std::sort(ranks.begin(), ranks.end());
}

void Decomposition::ghosts_below(int node, const Box& node_box, const Vec3& x, double halo, int owner,
                                 std::vector<int>& ranks) const {
  if (distance(node_box, x) > halo) return;
  const Node& n = nodes_[node];
  if (n.axis < 0) {
    if (n.rank != owner) ranks.push_back(n.rank);
    return;
  }
  Box below = node_box, above = node_box;
  at(below.hi, n.axis) = n.cut;
  at(above.lo, n.axis) = n.cut;
  ghosts_below(n.below, below, x, halo, owner, ranks);
  ghosts_below(n.above, above, x, halo, owner, ranks);
}

double load_imbalance(const std::vector<std::int64_t>& counts) {
  if (counts.empty()) return 0.0;
  std::int64_t total = 0, largest = 0;
  for (const std::int64_t c : counts) total += c, largest = std::max(largest, c);
  if (total == 0) return 0.0;
  return static_cast<double>(largest) * static_cast<double>(counts.size()) / static_cast<double>(total) - 1.0;
}

}  // namespace pdamp::dem
