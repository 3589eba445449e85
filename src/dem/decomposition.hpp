#pragma once
// Domain decomposition of the powder across processes (docs/scaling.md): which rank owns a particle, and
// which ranks hold a copy of it (a ghost) because it lies within the interaction range of their sub-domain.
//
// Each rank owns an axis-aligned box; the boxes tile space (their outer faces lie at infinity), so every
// point has exactly one owner. Two layouts:
// - slabs along one axis (the cavity's long axis), cut so that each holds an equal share of the particles:
// the
//   thread slabs of DemSystem, one level up;
// - recursive coordinate bisection: the ranks are halved, and the box cut across its longest extent at the
//   particle count the halves' rank counts call for, until every box has one rank.
// A box holds the points lo <= x < hi on each axis. Pure geometry: no messages here; the cuts are found from
// a counting function that a caller may sum over the ranks (particle_exchange.hpp does).
#include <cstdint>
#include <functional>
#include <vector>

#include "core/vec3.hpp"

namespace pdamp::dem {

struct Box {
  Vec3 lo, hi;

  bool contains(const Vec3& x) const {
    return x.x >= lo.x && x.x < hi.x && x.y >= lo.y && x.y < hi.y && x.z >= lo.z && x.z < hi.z;
  }
};

/// The whole of space.
Box unbounded_box();

/// Euclidean distance from x to the box (0 inside) [m].
double distance(const Box& box, const Vec3& x);

/// For each query position q on `axis`, how many particles inside `within` lie below it (coordinate < q).
/// A distributed caller returns the sum over all ranks, so that every rank finds the same cuts.
using CountBelow =
    std::function<std::vector<double>(const Box& within, int axis, const std::vector<double>& q)>;

class Decomposition {
 public:
  enum class Layout { kSlabs, kBisection };

  /// One rank owning everything.
  Decomposition();
  /// Slabs along `axis`: rank r owns cuts[r-1] <= x_axis < cuts[r] (cuts ascending, n_ranks - 1 of them).
  static Decomposition slabs(int axis, const std::vector<double>& cuts);
  /// Slabs along `axis` with equal particle counts: cut k at the smallest coordinate (to 1e-12 of the extent
  /// of `bounds`) below which k/n of the particles lie. `bounds` must hold every particle.
  static Decomposition balanced_slabs(const Box& bounds, int axis, int n_ranks,
                                      const CountBelow& count_below);
  /// Recursive coordinate bisection with equal particle counts (to one particle per cut).
  static Decomposition balanced_bisection(const Box& bounds, int n_ranks, const CountBelow& count_below);

  Layout layout() const { return layout_; }
  int n_ranks() const { return static_cast<int>(boxes_.size()); }
  /// Rank r's box.
  const Box& box(int r) const { return boxes_[r]; }
  /// The rank whose box holds x.
  int owner(const Vec3& x) const;
  /// The ranks other than owner(x) whose boxes lie within `halo` of x (distance <= halo), ascending.
  void ghost_ranks(const Vec3& x, double halo, std::vector<int>& ranks) const;

  /// Reads or writes the whole decomposition (core/archive.hpp; a decomposed run's checkpoints).
  template <class Archive>
  void archive_state(Archive& a) {
    a("decomposition.layout", layout_), a("decomposition.axis", axis_), a("decomposition.cuts", cuts_);
    a("decomposition.nodes", nodes_), a("decomposition.boxes", boxes_);
  }

 private:
  /// A node of the bisection tree: an inner node cuts its box on `axis` at `cut` (children below and above);
  /// a leaf (axis < 0) is rank `rank`'s box. Slabs are a tree too (a chain of cuts on one axis), searched by
  /// bisection of their cuts instead.
  struct Node {
    int axis = -1;
    double cut = 0.0;
    int below = -1, above = -1;
    int rank = 0;
  };
  void ghosts_below(int node, const Box& node_box, const Vec3& x, double halo, int owner,
                    std::vector<int>& ranks) const;

  Layout layout_ = Layout::kSlabs;
  int axis_ = 2;
  std::vector<double> cuts_;  ///< slabs: the n_ranks - 1 cuts
  std::vector<Node> nodes_;   ///< bisection: the tree, root first
  std::vector<Box> boxes_;
};

/// max over ranks of count / mean count - 1: 0 for a perfect balance (0 for no particles at all).
double load_imbalance(const std::vector<std::int64_t>& counts);

}  // namespace pdamp::dem
