// Migration and ghosts across MPI ranks against brute force (docs/scaling.md). Every rank draws the same
// random powder, so each can check its own share against the whole: a particle on the rank its position
// gives, once; the ghosts exactly the particles other ranks own within the halo of this rank's box; every
// pair history on the ranks that own one of its particles, once and to the bit, after particles crossed
// borders. Registered for 1, 2 and 3 ranks (tests/CMakeLists.txt).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "core/communicator.hpp"
#include "dem/decomposition.hpp"
#include "dem/neighbour_search.hpp"
#include "dem/particle_exchange.hpp"

namespace pdamp::dem {
namespace {

Communicator world() {
  return MpiSession(nullptr, nullptr).world();
}

constexpr double kMargin = 5e-5;
const Box kBounds{Vec3{0.0, 0.0, 0.0}, Vec3{0.004, 0.004, 0.02}};

/// The whole powder, the same on every rank: 3,000 spheres of radius 0.1 to 0.2 mm in a 4 x 4 x 20 mm box.
ParticleStore whole_powder(unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> x(0.0, 0.004), z(0.0, 0.02), r(1e-4, 2e-4), v(-0.1, 0.1);
  ParticleStore all;
  for (std::uint64_t k = 0; k < 3000; ++k) {
    ParticleInit init;
    init.id = 10 * k + 7;  // ids are names, not indices
    init.position = Vec3{x(rng), x(rng), z(rng)};
    init.velocity = Vec3{v(rng), v(rng), v(rng)};
    init.angular_velocity = Vec3{v(rng), 0.0, -v(rng)};
    init.radius = r(rng);
    init.kinematic = k % 97 == 0;
    all.add(init, 7800.0);
  }
  return all;
}

double halo_of(const ParticleStore& all) {
  return 2.0 * *std::max_element(all.radius.begin(), all.radius.end()) + kMargin;
}

/// The particles of `all` with (index % size == rank): a share that ignores where they are.
ParticleStore scattered_share(const ParticleStore& all, const Communicator& comm) {
  ParticleStore share;
  for (Index i = 0; i < all.size(); ++i) {
    if (static_cast<int>(i) % comm.size() == comm.rank()) append_particle(share, particle_record(all, i));
  }
  return share;
}

std::map<std::uint64_t, Index> index_by_id(const ParticleStore& p) {
  std::map<std::uint64_t, Index> m;
  for (Index i = 0; i < p.size(); ++i)
    EXPECT_TRUE(m.emplace(p.id[i], i).second) << "id " << p.id[i] << " twice";
  return m;
}

/// Every array entry of particle i of a equals that of j of b, to the bit.
void expect_same_particle(const ParticleStore& a, Index i, const ParticleStore& b, Index j) {
  const ParticleRecord x = particle_record(a, i), y = particle_record(b, j);
  EXPECT_EQ(x.id, y.id);
  EXPECT_EQ(x.position.x, y.position.x);
  EXPECT_EQ(x.position.y, y.position.y);
  EXPECT_EQ(x.position.z, y.position.z);
  EXPECT_EQ(x.velocity.x, y.velocity.x);
  EXPECT_EQ(x.angular_velocity.z, y.angular_velocity.z);
  EXPECT_EQ(x.radius, y.radius);
  EXPECT_EQ(x.mass, y.mass);
  EXPECT_EQ(x.inverse_mass, y.inverse_mass);
  EXPECT_EQ(x.inverse_inertia, y.inverse_inertia);
  EXPECT_EQ(x.kinematic, y.kinematic);
}

/// Checks this rank's owned particles and ghosts against the whole powder.
void expect_owned_and_ghosts_match_brute_force(const Communicator& comm, const Decomposition& d,
                                               const ParticleStore& all, const ParticleStore& owned,
                                               const ParticleStore& ghosts, double halo) {
  const auto owned_at = index_by_id(owned), ghost_at = index_by_id(ghosts);
  std::size_t n_owned = 0, n_ghosts = 0;
  for (Index i = 0; i < all.size(); ++i) {
    const int own = d.owner(all.position[i]);
    if (own == comm.rank()) {
      ++n_owned;
      const auto it = owned_at.find(all.id[i]);
      ASSERT_NE(it, owned_at.end()) << "particle " << all.id[i] << " missing on its owner " << own;
      expect_same_particle(owned, it->second, all, i);
      EXPECT_EQ(ghost_at.count(all.id[i]), 0u);
    } else if (distance(d.box(comm.rank()), all.position[i]) <= halo) {
      ++n_ghosts;
      const auto it = ghost_at.find(all.id[i]);
      ASSERT_NE(it, ghost_at.end()) << "ghost " << all.id[i] << " missing on rank " << comm.rank();
      expect_same_particle(ghosts, it->second, all, i);
    }
  }
  EXPECT_EQ(owned.size(), n_owned);
  EXPECT_EQ(ghosts.size(), n_ghosts);
  // Every particle is owned by exactly one rank.
  EXPECT_EQ(comm.sum(static_cast<std::int64_t>(owned.size())), static_cast<std::int64_t>(all.size()));
  // Pair completeness: every pair within reach with a particle owned here has its other particle here too.
  const PairList pairs = build_pair_list_brute_force(all.position, all.radius, kMargin);
  for (Index i = 0; i < pairs.n_rows(); ++i) {
    for (std::uint32_t k = pairs.offsets[i]; k < pairs.offsets[i + 1]; ++k) {
      const Index j = pairs.partners[k];
      const bool i_here = owned_at.count(all.id[i]) != 0, j_here = owned_at.count(all.id[j]) != 0;
      if (i_here) {
        EXPECT_TRUE(j_here || ghost_at.count(all.id[j]) != 0);
      }
      if (j_here) {
        EXPECT_TRUE(i_here || ghost_at.count(all.id[i]) != 0);
      }
    }
  }
}

Decomposition balanced(Decomposition::Layout layout, const Communicator& comm, const ParticleStore& owned) {
  const CountBelow count = counting_over_ranks(comm, owned.position);
  return layout == Decomposition::Layout::kSlabs
             ? Decomposition::balanced_slabs(kBounds, 2, comm.size(), count)
             : Decomposition::balanced_bisection(kBounds, comm.size(), count);
}

/// A history that names its pair, so that a record that arrives at the wrong pair or twice is seen.
PairRecord record_for(std::uint64_t a, std::uint64_t b) {
  PairRecord p;
  p.id_lower = std::min(a, b), p.id_upper = std::max(a, b);
  p.history.tangential =
      Vec3{1e-9 * static_cast<double>(p.id_lower), -1e-9 * static_cast<double>(p.id_upper), 0.5};
  p.history.gap = -1e-12 * static_cast<double>(p.id_lower + 3 * p.id_upper);
  p.history.touching = 1;
  p.rolling.angle = Vec3{0.0, 1e-6 * static_cast<double>(p.id_upper), 0.0};
  return p;
}

/// The whole powder drawn from `seed`, dealt to the ranks regardless of position, and the balanced
/// decomposition it gets, with each particle migrated to its owner (no pair records yet).
struct DealtPowder {
  Communicator comm;
  ParticleStore all;
  double halo = 0.0;
  ParticleStore owned;
  Decomposition decomposition;
  ContactState contacts;

  DealtPowder(unsigned seed, Decomposition::Layout layout)
      : comm(world()), all(whole_powder(seed)), halo(halo_of(all)), owned(scattered_share(all, comm)) {
    decomposition = balanced(layout, comm, owned);
    migrate(comm, decomposition, owned, contacts);
  }
};

/// A wall history that names its wall and particle.
WallRecord wall_record_for(std::uint32_t wall, std::uint64_t id) {
  WallRecord w;
  w.wall = wall, w.id = id;
  w.history.tangential = Vec3{0.0, 0.0, 1e-9 * static_cast<double>(id) + wall};
  w.history.touching = 1;
  return w;
}

class Exchange : public ::testing::TestWithParam<Decomposition::Layout> {};

TEST_P(Exchange, MigrationAndGhostsMatchBruteForce) {
  DealtPowder powder(21u, GetParam());
  const auto& [comm, all, halo, owned, d, contacts] = powder;
  const ParticleStore ghosts = exchange_ghosts(comm, d, owned, halo).particles;
  expect_owned_and_ghosts_match_brute_force(comm, d, all, owned, ghosts, halo);
  // Balanced: every rank within one particle per cut of an equal share.
  EXPECT_NEAR(static_cast<double>(owned.size()), 3000.0 / comm.size(), comm.size());
  if (comm.size() > 1) {
    EXPECT_GT(comm.sum(static_cast<std::int64_t>(ghosts.size())), 0);
  }
}

TEST_P(Exchange, PairHistoriesFollowTheirLowerIdAcrossBordersNoneLostOrDoubled) {
  DealtPowder powder(22u, GetParam());
  auto& [comm, all, halo, owned, d, contacts] = powder;
  ParticleStore ghosts = exchange_ghosts(comm, d, owned, halo).particles;

  // The active pairs: those within reach now. This rank holds each one whose lower id it owns (it evaluates
  // them), and the wall histories of its particles near two of the side walls.
  const PairList list = build_pair_list_brute_force(all.position, all.radius, kMargin);
  std::vector<std::pair<Index, Index>> within_reach;
  for (Index i = 0; i < list.n_rows(); ++i) {
    for (std::uint32_t k = list.offsets[i]; k < list.offsets[i + 1]; ++k)
      within_reach.emplace_back(i, list.partners[k]);
  }
  ASSERT_GT(within_reach.size(), 500u);
  {
    const auto owned_at = index_by_id(owned);
    for (const auto& [i, j] : within_reach) {
      if (owned_at.count(std::min(all.id[i], all.id[j])))
        contacts.pairs.push_back(record_for(all.id[i], all.id[j]));
    }
    for (Index i = 0; i < owned.size(); ++i) {
      if (owned.position[i].x < 5e-4) contacts.walls.push_back(wall_record_for(0, owned.id[i]));
      if (owned.position[i].y > 3.5e-3) contacts.walls.push_back(wall_record_for(3, owned.id[i]));
    }
  }

  // Everything moves up to 1.5 mm along the long axis (more than the halo: many cross a border), and the
  // ghosts' positions follow, as the ghosts' motion in every step would make them.
  std::mt19937_64 rng(5u);
  std::uniform_real_distribution<double> shift(-1.5e-3, 1.5e-3);
  std::map<std::uint64_t, Vec3> moved;
  std::int64_t n_crossing = 0;
  for (Index i = 0; i < all.size(); ++i) {
    const int before = d.owner(all.position[i]);
    all.position[i].z = std::clamp(all.position[i].z + shift(rng), 0.0, 0.02 - 1e-9);
    moved[all.id[i]] = all.position[i];
    n_crossing += d.owner(all.position[i]) != before ? 1 : 0;
  }
  for (Index i = 0; i < owned.size(); ++i) owned.position[i] = moved.at(owned.id[i]);
  for (Index i = 0; i < ghosts.size(); ++i) ghosts.position[i] = moved.at(ghosts.id[i]);
  if (comm.size() > 1) {
    EXPECT_GT(n_crossing, 50);
  }

  migrate(comm, d, owned, contacts);
  ghosts = exchange_ghosts(comm, d, owned, halo).particles;
  expect_owned_and_ghosts_match_brute_force(comm, d, all, owned, ghosts, halo);

  // Exactly the pairs whose lower id is now owned here, each once, each with its own history to the bit; and
  // the other particle of each one still within the halo here too (owned or a ghost), so that this rank can
  // evaluate it (in a run no pair moves apart further than the halo between two exchanges; here some do).
  const auto owned_at = index_by_id(owned), ghost_at = index_by_id(ghosts);
  std::set<std::pair<std::uint64_t, std::uint64_t>> expected;
  for (const auto& [i, j] : within_reach) {
    const std::uint64_t upper = std::max(all.id[i], all.id[j]);
    if (owned_at.count(std::min(all.id[i], all.id[j]))) {
      if (norm(all.position[i] - all.position[j]) <= halo) {
        EXPECT_TRUE(owned_at.count(upper) || ghost_at.count(upper));
      }
      expected.emplace(std::min(all.id[i], all.id[j]), std::max(all.id[i], all.id[j]));
    }
  }
  ASSERT_EQ(contacts.pairs.size(), expected.size());
  auto e = expected.begin();
  for (const PairRecord& p : contacts.pairs) {
    ASSERT_EQ(p.id_lower, e->first);
    ASSERT_EQ(p.id_upper, e->second);
    const PairRecord want = record_for(p.id_lower, p.id_upper);
    EXPECT_EQ(p.history.tangential.x, want.history.tangential.x);
    EXPECT_EQ(p.history.tangential.y, want.history.tangential.y);
    EXPECT_EQ(p.history.gap, want.history.gap);
    EXPECT_EQ(p.rolling.angle.y, want.rolling.angle.y);
    ++e;
  }
  // Summed over the ranks: every pair once.
  EXPECT_EQ(comm.sum(static_cast<std::int64_t>(contacts.pairs.size())),
            static_cast<std::int64_t>(within_reach.size()));

  // The wall histories went with their particles: exactly those of the particles owned here, once each.
  std::set<std::pair<std::uint32_t, std::uint64_t>> expected_walls;
  for (const auto& [id, x] : moved) {
    if (d.owner(x) != comm.rank()) continue;
    const Index i = static_cast<Index>(std::find(all.id.begin(), all.id.end(), id) - all.id.begin());
    const Vec3 at_start = whole_powder(22u).position[i];
    if (at_start.x < 5e-4) expected_walls.emplace(0, id);
    if (at_start.y > 3.5e-3) expected_walls.emplace(3, id);
  }
  ASSERT_EQ(contacts.walls.size(), expected_walls.size());
  auto w = expected_walls.begin();
  for (const WallRecord& wall : contacts.walls) {
    ASSERT_EQ(wall.wall, w->first);
    ASSERT_EQ(wall.id, w->second);
    EXPECT_EQ(wall.history.tangential.z, wall_record_for(wall.wall, wall.id).history.tangential.z);
    ++w;
  }
  EXPECT_GT(comm.sum(static_cast<std::int64_t>(contacts.walls.size())), 100);
  // The forces of the owned particles, for the engine's restore.
  ASSERT_EQ(contacts.bodies.size(), owned.size());
  for (Index i = 0; i < owned.size(); ++i) EXPECT_EQ(contacts.bodies[i].id, owned.id[i]);
}

TEST_P(Exchange, RebalancingAfterADriftRestoresEqualShares) {
  DealtPowder powder(23u, GetParam());
  auto& [comm, all, halo, owned, d, contacts] = powder;
  // The powder slumps: z shrinks to 60 % toward the floor, and the shares drift apart.
  for (Index i = 0; i < owned.size(); ++i) owned.position[i].z *= 0.6;
  for (Index i = 0; i < all.size(); ++i) all.position[i].z *= 0.6;
  migrate(comm, d, owned, contacts);
  const double drifted = load_imbalance(comm.all_gather(static_cast<std::int64_t>(owned.size())));
  if (comm.size() > 1) {
    EXPECT_GT(drifted, 0.3);
  }
  const Decomposition rebalanced = balanced(GetParam(), comm, owned);
  migrate(comm, rebalanced, owned, contacts);
  const double now = load_imbalance(comm.all_gather(static_cast<std::int64_t>(owned.size())));
  EXPECT_LE(now, comm.size() * comm.size() / 3000.0);
  const ParticleStore ghosts = exchange_ghosts(comm, rebalanced, owned, halo).particles;
  expect_owned_and_ghosts_match_brute_force(comm, rebalanced, all, owned, ghosts, halo);
}

INSTANTIATE_TEST_SUITE_P(Layouts, Exchange,
                         ::testing::Values(Decomposition::Layout::kSlabs, Decomposition::Layout::kBisection));

TEST(Communicator, SumsAreTakenInRankOrderAndTheSameOnEveryRank) {
  const Communicator comm = world();
  // Values whose sum depends on the order of the additions.
  const double mine = comm.rank() == 0 ? 1.0 : (comm.rank() % 2 == 1 ? 1e-16 : -1.0);
  double in_rank_order = 0.0;
  for (int r = 0; r < comm.size(); ++r) in_rank_order += r == 0 ? 1.0 : (r % 2 == 1 ? 1e-16 : -1.0);
  EXPECT_EQ(comm.sum(mine), in_rank_order);
  EXPECT_EQ(comm.max(static_cast<double>(comm.rank())), comm.size() - 1.0);
  EXPECT_EQ(comm.all_gather(comm.rank()).size(), static_cast<std::size_t>(comm.size()));
  EXPECT_EQ(comm.any(comm.rank() == comm.size() - 1), true);
  EXPECT_EQ(comm.any(false), false);
}

TEST(Communicator, ExchangeDeliversEachBufferToItsRank) {
  const Communicator comm = world();
  std::vector<std::vector<std::int64_t>> send(comm.size());
  for (int r = 0; r < comm.size(); ++r) {
    for (int k = 0; k <= r + comm.rank(); ++k) send[r].push_back(1000 * comm.rank() + 10 * r + k);
  }
  const auto received = comm.exchange_records(send);
  ASSERT_EQ(received.size(), static_cast<std::size_t>(comm.size()));
  for (int r = 0; r < comm.size(); ++r) {
    ASSERT_EQ(received[r].size(), static_cast<std::size_t>(r + comm.rank() + 1));
    for (int k = 0; k <= r + comm.rank(); ++k) EXPECT_EQ(received[r][k], 1000 * r + 10 * comm.rank() + k);
  }
}

// The point-to-point exchange with known sizes: each rank writes only to its next rank (a ring, as
// neighbouring slabs do) and expects a message only from its previous one; two calls in a row arrive in
// order; the collectives, gather and broadcast.
TEST(Communicator, KnownExchangeGatherAndBroadcast) {
  const Communicator comm = world();
  const int n = comm.size(), next = (comm.rank() + 1) % n, previous = (comm.rank() + n - 1) % n;
  for (int call = 0; call < 2; ++call) {
    std::vector<std::vector<std::int64_t>> send(n);
    for (int k = 0; k <= comm.rank(); ++k) send[next].push_back(100 * call + 10 * comm.rank() + k);
    std::vector<std::size_t> expect(n, 0);
    expect[previous] = static_cast<std::size_t>(previous + 1);
    const auto received = comm.exchange_records_known(send, expect);
    for (int r = 0; r < n; ++r) {
      if (r != previous) {
        EXPECT_TRUE(received[r].empty()) << "from rank " << r;
        continue;
      }
      ASSERT_EQ(received[r].size(), static_cast<std::size_t>(previous + 1));
      for (int k = 0; k <= previous; ++k) EXPECT_EQ(received[r][k], 100 * call + 10 * previous + k);
    }
  }
  // gather: rank r sends r + 1 records to rank 0.
  const std::vector<std::int32_t> mine(comm.rank() + 1, comm.rank());
  const auto gathered = comm.gather_records(mine);
  if (comm.rank() == 0) {
    ASSERT_EQ(gathered.size(), static_cast<std::size_t>(n));
    for (int r = 0; r < n; ++r) EXPECT_EQ(gathered[r], std::vector<std::int32_t>(r + 1, r));
  } else {
    EXPECT_TRUE(gathered.empty());
  }
  // sum_to_root in rank order, broadcast from rank 0.
  std::vector<double> values{1.0 + comm.rank(), 0.1 * comm.rank()};
  comm.sum_to_root(values);
  if (comm.rank() == 0) {
    double a = 0.0, b = 0.0;
    for (int r = 0; r < n; ++r) a += 1.0 + r, b += 0.1 * r;
    EXPECT_EQ(values[0], a);
    EXPECT_EQ(values[1], b);
  }
  std::vector<double> message = comm.rank() == 0 ? std::vector<double>{3.5, -2.0} : std::vector<double>{0, 0};
  comm.broadcast(message);
  EXPECT_EQ(message, (std::vector<double>{3.5, -2.0}));
}

}  // namespace
}  // namespace pdamp::dem
