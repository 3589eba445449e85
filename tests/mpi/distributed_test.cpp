// The decomposed powder against the serial engine (docs/scaling.md): every rank also runs the whole powder
// serially, and the particles' states and the energy ledger of the distributed run are compared with it.
// Registered for 1, 2 and 3 ranks (tests/CMakeLists.txt).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "../dem/dem_fixtures.hpp"
#include "core/communicator.hpp"
#include "dem/distributed_system.hpp"
#include "powder_fixtures.hpp"

namespace pdamp::dem {
namespace {

using testing::kDt;
using testing::kHi;
using testing::kLo;
using testing::make_box;
using testing::make_law;
using testing::make_params;
using testing::share_of;
using testing::thrown_powder;

struct Comparison {
  double position = 0.0, velocity = 0.0, angular_velocity = 0.0;  ///< largest differences
  bool bitwise = true;
};

Comparison compare(const std::vector<ParticleRecord>& distributed, const DemSystem& serial) {
  const ParticleStore& p = serial.particles();
  std::map<std::uint64_t, Index> index;
  for (Index i = 0; i < p.size(); ++i) index[p.id[i]] = i;
  EXPECT_EQ(distributed.size(), static_cast<std::size_t>(p.size()));
  Comparison c;
  for (const ParticleRecord& r : distributed) {
    const Index i = index.at(r.id);
    c.position = std::max(c.position, norm(r.position - p.position[i]));
    c.velocity = std::max(c.velocity, norm(r.velocity - p.velocity[i]));
    c.angular_velocity = std::max(c.angular_velocity, norm(r.angular_velocity - p.angular_velocity[i]));
    c.bitwise = c.bitwise && r.position.x == p.position[i].x && r.position.y == p.position[i].y &&
                r.position.z == p.position[i].z && r.velocity.x == p.velocity[i].x &&
                r.angular_velocity.z == p.angular_velocity[i].z;
  }
  return c;
}

class Distributed : public ::testing::TestWithParam<Decomposition::Layout> {};

TEST_P(Distributed, PowderFollowsTheSerialRunAndItsLedger) {
  const Communicator comm = MpiSession(nullptr, nullptr).world();
  const DemParams params = make_params(make_law(0.5, 0.4), kDt, Vec3{0.0, 0.0, -9.81});
  const ParticleStore all = thrown_powder();
  DemSystem serial(params, all, make_box(kLo, kHi));
  DecompositionParams layout;
  layout.layout = GetParam();
  DistributedDem distributed(comm, params, share_of(all, comm), make_box(kLo, kHi), layout);

  constexpr int kSteps = 600;
  for (int n = 0; n < kSteps; ++n) {
    serial.step();
    distributed.step();
  }
  const Comparison c = compare(distributed.gather_all(), serial);
  const EnergyLedger e = distributed.energy(), s = serial.energy();
  if (comm.rank() == 0) {
    std::printf(
        "%d ranks: largest differences to the serial run after %d steps: position %.3e m, velocity "
        "%.3e m/s, angular velocity %.3e rad/s; %lld redistributions, %lld re-balances; friction "
        "dissipated %.9e J (serial %.9e J), closure %.3e J (serial %.3e J)\n",
        comm.size(), kSteps, c.position, c.velocity, c.angular_velocity,
        static_cast<long long>(distributed.n_redistributions()),
        static_cast<long long>(distributed.n_rebalances()), e.dissipated_friction, s.dissipated_friction,
        e.closure(), s.closure());
  }
  // The motion was real: the powder dissipated, and the ranks rebuilt their shares several times.
  ASSERT_GT(s.dissipated_friction, 0.0);
  ASSERT_GT(s.dissipated_normal, 0.0);
  EXPECT_GT(distributed.n_redistributions(), 3);
  if (comm.size() == 1) {
    // One rank is the serial engine with its lists rebuilt through the contact state: the same bits.
    EXPECT_TRUE(c.bitwise);
  }
  // Many particles changed rank, with their contact histories.
  if (comm.size() > 1) {
    std::int64_t n_crossed = 0;
    for (Index i = 0; i < all.size(); ++i) {
      const Index j = serial.index_of(all.id[i]);
      n_crossed += distributed.decomposition().owner(all.position[i]) !=
                           distributed.decomposition().owner(serial.particles().position[j])
                       ? 1
                       : 0;
    }
    EXPECT_GT(n_crossed, 30);
  }
  // On more ranks a particle's force is summed in another order (its rank's pairs, then the other ranks'
  // parts), so the runs part by rounding, which the collisions amplify: measured 5e-18 m, 8e-15 m/s and
  // 7e-11 rad/s on 3 ranks; the friction and impact dissipation agree to ten digits.
  EXPECT_LT(c.position, 1e-14);
  EXPECT_LT(c.velocity, 1e-10);
  EXPECT_LT(c.angular_velocity, 1e-7);
  EXPECT_NEAR(e.dissipated_friction, s.dissipated_friction, 1e-9 * s.dissipated_friction);
  EXPECT_NEAR(e.dissipated_normal, s.dissipated_normal, 1e-9 * s.dissipated_normal);
  EXPECT_NEAR(e.kinetic_translational, s.kinetic_translational, 1e-9 * s.kinetic_translational);
  EXPECT_NEAR(e.initial_total, s.initial_total, 1e-12 * std::abs(s.initial_total));
  // The ledger closes as the serial one does.
  EXPECT_LT(std::abs(e.closure()), 10.0 * std::abs(s.closure()) + 1e-12 * std::abs(s.initial_total));
  for (std::size_t w = 0; w < 6; ++w) {
    const Vec3 fd = distributed.wall_force(w), fs = serial.wall_force(w);
    EXPECT_LT(norm(fd - fs), 1e-6 * (norm(fs) + 1e-9)) << "wall " << w;
  }
}

// A moving wall: the lid comes down at 0.5 m/s onto the thrown powder. Every redistribution builds the new
// engines' wall lists where the lid is then (with its list built at t = 0 the lid would pass through the
// particles it has met since).
TEST(DistributedWalls, AMovingLidFollowsTheSerialRun) {
  const Communicator comm = MpiSession(nullptr, nullptr).world();
  const DemParams params = make_params(make_law(0.5, 0.4), kDt, Vec3{0.0, 0.0, -9.81});
  const ParticleStore all = thrown_powder();
  std::vector<PlaneWall> walls = make_box(kLo, Vec3{kHi.x, kHi.y, 12.1e-3});
  walls.back().motion.kind = WallMotion::Kind::velocity;
  walls.back().motion.velocity = Vec3{0.0, 0.0, -0.5};
  DemSystem serial(params, all, walls);
  DistributedDem distributed(comm, params, share_of(all, comm), walls);
  constexpr int kSteps = 800;  // 0.2 mm of the lid's travel, into the top layer
  for (int n = 0; n < kSteps; ++n) {
    serial.step();
    distributed.step();
  }
  const Comparison c = compare(distributed.gather_all(), serial);
  const Vec3 lid = distributed.wall_force(5), lid_serial = serial.wall_force(5);
  if (comm.rank() == 0) {
    std::printf(
        "%d ranks, moving lid: position %.3e m, velocity %.3e m/s; lid force %.9e N (serial %.9e N); %lld "
        "redistributions\n",
        comm.size(), c.position, c.velocity, lid.z, lid_serial.z,
        static_cast<long long>(distributed.n_redistributions()));
  }
  ASSERT_GT(lid_serial.z, 0.0);  // the powder pushes the lid back
  // A few redistributions, not one per step (a list left at t = 0 would be stale at once, every step).
  EXPECT_GT(distributed.n_redistributions(), 3);
  EXPECT_LT(distributed.n_redistributions(), 40);
  if (comm.size() == 1) {
    EXPECT_TRUE(c.bitwise);
  }
  EXPECT_LT(c.position, 1e-14);
  EXPECT_LT(c.velocity, 1e-10);
  EXPECT_LT(norm(lid - lid_serial), 1e-6 * norm(lid_serial));
  const EnergyLedger e = distributed.energy(), s = serial.energy();
  EXPECT_NEAR(e.wall_work, s.wall_work, 1e-9 * std::abs(s.wall_work));
  EXPECT_NEAR(e.dissipated_friction, s.dissipated_friction, 1e-9 * s.dissipated_friction);
}

// The changes a preparation makes between steps (DemSystem's add_particles, remove_particles, set_gravity,
// set_contact_law, set_stiffness, set_wall_motion), made on every rank of a decomposed powder and on the
// serial engine alike, with steps between them: the runs stay together and the ledgers close alike.
TEST(DistributedOperations, APreparationsChangesFollowTheSerialRun) {
  const Communicator comm = MpiSession(nullptr, nullptr).world();
  const DemParams params = make_params(make_law(0.5, 0.4), kDt, Vec3{0.0, 0.0, -9.81});
  const ParticleStore all = thrown_powder();
  DemSystem serial(params, all, testing::preparation_box());
  DistributedDem distributed(comm, params, share_of(all, comm), testing::preparation_box());
  auto run = [&](int steps) {
    for (int n = 0; n < steps; ++n) {
      serial.step();
      distributed.step();
    }
  };
  testing::make_preparation_changes(serial, distributed, params.law, all, run);
  const Comparison c = compare(distributed.gather_all(), serial);
  const EnergyLedger e = distributed.energy(), s = serial.energy();
  if (comm.rank() == 0) {
    std::printf(
        "%d ranks, a preparation's changes: position %.3e m, velocity %.3e m/s; friction %.9e J (serial "
        "%.9e J), wall work %.9e J (%.9e J), closure %.3e J (%.3e J), initial %.9e J (%.9e J); %lld "
        "redistributions\n",
        comm.size(), c.position, c.velocity, e.dissipated_friction, s.dissipated_friction, e.wall_work,
        s.wall_work, e.closure(), s.closure(), e.initial_total, s.initial_total,
        static_cast<long long>(distributed.n_redistributions()));
  }
  EXPECT_EQ(comm.sum(static_cast<std::int64_t>(distributed.n_owned())),
            static_cast<std::int64_t>(serial.particles().size()));
  ASSERT_GT(std::abs(s.wall_work), 0.0);  // the lid came down onto the powder
  if (comm.size() == 1) {
    EXPECT_TRUE(c.bitwise);
  }
  EXPECT_LT(c.position, 1e-12);
  EXPECT_LT(c.velocity, 1e-8);
  EXPECT_NEAR(e.dissipated_friction, s.dissipated_friction, 1e-8 * s.dissipated_friction);
  EXPECT_NEAR(e.dissipated_normal, s.dissipated_normal, 1e-8 * s.dissipated_normal);
  EXPECT_NEAR(e.wall_work, s.wall_work, 1e-8 * std::abs(s.wall_work));
  EXPECT_NEAR(e.initial_total, s.initial_total, 1e-10 * std::abs(s.initial_total));
  EXPECT_LT(std::abs(e.closure() - s.closure()), 1e-8 * s.dissipated_total());
}

INSTANTIATE_TEST_SUITE_P(Layouts, Distributed,
                         ::testing::Values(Decomposition::Layout::kSlabs, Decomposition::Layout::kBisection));

}  // namespace
}  // namespace pdamp::dem
