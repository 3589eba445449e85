// The domain decomposition's geometry against brute force (docs/scaling.md): every point has one owner, the
// owner's box holds it, the ghost ranks are exactly the other boxes within the halo, and the balanced cuts
// share the particles out equally. The messages are tested under MPI (tests/mpi).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "core/communicator.hpp"
#include "dem/decomposition.hpp"
#include "dem/particle_exchange.hpp"

namespace pdamp::dem {
namespace {

std::vector<Vec3> random_points(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> x(0.0, 0.01), y(0.0, 0.004), z(-0.02, 0.05);
  std::vector<Vec3> points(n);
  for (Vec3& p : points) p = Vec3{x(rng), y(rng), z(rng)};
  return points;
}

const Box kBounds{Vec3{0.0, 0.0, -0.02}, Vec3{0.01, 0.004, 0.05}};

Decomposition balanced(Decomposition::Layout layout, int n_ranks, const std::vector<Vec3>& points,
                       const Communicator& serial) {
  const CountBelow count = counting_over_ranks(serial, points);
  return layout == Decomposition::Layout::kSlabs ? Decomposition::balanced_slabs(kBounds, 2, n_ranks, count)
                                                 : Decomposition::balanced_bisection(kBounds, n_ranks, count);
}

class DecompositionGeometry : public ::testing::TestWithParam<std::tuple<Decomposition::Layout, int>> {};

TEST_P(DecompositionGeometry, OwnersGhostRanksAndBalanceMatchBruteForce) {
  const auto [layout, n_ranks] = GetParam();
  const Communicator serial;
  const std::vector<Vec3> points = random_points(6000, 7u + static_cast<unsigned>(n_ranks));
  const Decomposition d = balanced(layout, n_ranks, points, serial);
  ASSERT_EQ(d.n_ranks(), n_ranks);

  std::vector<std::int64_t> counts(n_ranks, 0);
  const double halo = 1.3e-3;
  std::vector<int> ranks;
  std::size_t n_ghost_copies = 0;
  for (const Vec3& x : points) {
    int n_holding = 0;
    for (int r = 0; r < n_ranks; ++r) n_holding += d.box(r).contains(x) ? 1 : 0;
    ASSERT_EQ(n_holding, 1);
    const int own = d.owner(x);
    ASSERT_TRUE(d.box(own).contains(x));
    ++counts[own];
    d.ghost_ranks(x, halo, ranks);
    std::vector<int> expected;
    for (int r = 0; r < n_ranks; ++r) {
      if (r != own && distance(d.box(r), x) <= halo) expected.push_back(r);
    }
    ASSERT_EQ(ranks, expected);
    n_ghost_copies += ranks.size();
  }
  // Equal shares: one particle per cut at most, the bisection's halves of odd rank counts included.
  const std::int64_t n = static_cast<std::int64_t>(points.size());
  for (int r = 0; r < n_ranks; ++r) EXPECT_NEAR(counts[r], static_cast<double>(n) / n_ranks, n_ranks) << r;
  EXPECT_LT(load_imbalance(counts), 2.0 * n_ranks * n_ranks / static_cast<double>(n));
  if (n_ranks > 1) {
    EXPECT_GT(n_ghost_copies, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(Layouts, DecompositionGeometry,
                         ::testing::Combine(::testing::Values(Decomposition::Layout::kSlabs,
                                                              Decomposition::Layout::kBisection),
                                            ::testing::Values(1, 2, 3, 4, 5)));

TEST(Decomposition, PointsOnACutBelongToTheUpperBoxAndReachTheLowerAtZeroDistance) {
  const Decomposition d = Decomposition::slabs(2, {0.0, 1.0});
  EXPECT_EQ(d.owner(Vec3{0, 0, -1e-300}), 0);
  EXPECT_EQ(d.owner(Vec3{0, 0, 0.0}), 1);
  EXPECT_EQ(d.owner(Vec3{0, 0, 1.0}), 2);
  std::vector<int> ranks;
  d.ghost_ranks(Vec3{0, 0, 0.0}, 0.0, ranks);
  EXPECT_EQ(ranks, std::vector<int>{0});
  d.ghost_ranks(Vec3{0, 0, 0.5}, 0.5, ranks);
  EXPECT_EQ(ranks, (std::vector<int>{0, 2}));
  d.ghost_ranks(Vec3{0, 0, 0.5}, 0.4999, ranks);
  EXPECT_TRUE(ranks.empty());
}

TEST(Decomposition, BisectionCutsTheLongestExtentFirst) {
  const Communicator serial;
  const std::vector<Vec3> points = random_points(2000, 3u);
  const Decomposition d = balanced(Decomposition::Layout::kBisection, 2, points, serial);
  // The box is 70 mm long in z and 10 and 4 mm across: the one cut is across z, near the median.
  EXPECT_TRUE(std::isinf(d.box(0).lo.z));
  EXPECT_TRUE(std::isinf(d.box(0).hi.x) && std::isinf(d.box(0).lo.y));
  EXPECT_EQ(d.box(0).hi.z, d.box(1).lo.z);
  EXPECT_NEAR(d.box(0).hi.z, 0.015, 0.004);
}

TEST(Decomposition, ImbalanceIsTheLargestShareOverTheMeanLessOne) {
  EXPECT_DOUBLE_EQ(load_imbalance({10, 10, 10}), 0.0);
  EXPECT_DOUBLE_EQ(load_imbalance({5, 10, 15}), 0.5);
  EXPECT_DOUBLE_EQ(load_imbalance({0, 0}), 0.0);
}

TEST(ParticleExchange, OneRankKeepsEveryParticleAndPairAndHasNoGhosts) {
  const Communicator serial;
  ParticleStore owned;
  const std::vector<Vec3> points = random_points(200, 11u);
  for (std::size_t k = 0; k < points.size(); ++k) {
    ParticleInit init;
    init.id = 1000 + k, init.position = points[k], init.radius = 1e-4;
    owned.add(init, 7800.0);
  }
  ContactState contacts;
  std::vector<PairRecord>& pairs = contacts.pairs;
  pairs.resize(2);
  pairs[0].id_lower = 1003, pairs[0].id_upper = 1010, pairs[0].history.gap = -1e-6;
  pairs[1].id_lower = 1001, pairs[1].id_upper = 1002;
  const ParticleStore before = owned;
  const Decomposition one;
  EXPECT_EQ(exchange_ghosts(serial, one, owned, 1e-3).particles.size(), 0u);
  migrate(serial, one, owned, contacts);
  EXPECT_EQ(owned.id, before.id);
  EXPECT_EQ(owned.mass, before.mass);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].id_lower, 1001u);  // sorted
  EXPECT_EQ(pairs[1].history.gap, -1e-6);
  EXPECT_EQ(contacts.bodies.size(), owned.size());
  // A record whose lower id is not owned here is a broken invariant, named.
  pairs.emplace_back();
  pairs.back().id_lower = 1, pairs.back().id_upper = 2;
  EXPECT_THROW(migrate(serial, one, owned, contacts), Error);
}

}  // namespace
}  // namespace pdamp::dem
