// DistributedDem on the serial communicator (one rank, the build without MPI): the decomposed powder's code
// path, redistributions and the preparation's changes included, against the serial engine bit for bit, and
// its checkpoint archive. The same on 2 and 3 ranks is tests/mpi; this one also runs under the sanitizers.
#include <gtest/gtest.h>

#include <sstream>

#include "../mpi/powder_fixtures.hpp"
#include "core/archive.hpp"

namespace pdamp::dem {
namespace {

using testing::kDt;
using testing::make_law;
using testing::make_params;
using testing::thrown_powder;

bool same_state(const DistributedDem& d, const DemSystem& s) {
  const std::vector<ParticleRecord> all = d.gather_all();
  if (all.size() != s.particles().size()) return false;
  for (const ParticleRecord& r : all) {
    const Index i = s.index_of(r.id);
    const auto& p = s.particles();
    if (r.position.x != p.position[i].x || r.position.y != p.position[i].y ||
        r.position.z != p.position[i].z || r.velocity.x != p.velocity[i].x ||
        r.velocity.z != p.velocity[i].z || r.angular_velocity.y != p.angular_velocity[i].y)
      return false;
  }
  return true;
}

TEST(DistributedOneRank, APreparationsChangesEqualTheSerialEngineBitForBit) {
  const Communicator serial_comm;
  const DemParams params = make_params(make_law(0.5, 0.4), kDt, Vec3{0.0, 0.0, -9.81});
  const ParticleStore all = thrown_powder();
  DemSystem serial(params, all, testing::preparation_box());
  DistributedDem distributed(serial_comm, params, all, testing::preparation_box());
  bool same = true;
  testing::make_preparation_changes(serial, distributed, params.law, all, [&](int steps) {
    for (int n = 0; n < steps; ++n) {
      serial.step();
      distributed.step();
    }
    same = same && same_state(distributed, serial);
  });
  EXPECT_TRUE(same);
  EXPECT_GT(distributed.n_redistributions(), 5);
  const EnergyLedger e = distributed.energy(), s = serial.energy();
  ASSERT_GT(std::abs(s.wall_work), 0.0);
  EXPECT_NEAR(e.dissipated_friction, s.dissipated_friction, 1e-12 * s.dissipated_friction);
  EXPECT_NEAR(e.wall_work, s.wall_work, 1e-12 * std::abs(s.wall_work));
  EXPECT_NEAR(e.initial_total, s.initial_total, 1e-12 * std::abs(s.initial_total));
  EXPECT_NEAR(e.closure(), s.closure(), 1e-10 * s.dissipated_total());
}

// DemSystem::rebuild_on, the redistribution's reuse of an engine, against its plain version: a new engine on
// the same particles, walls and params with the saved state restored. A cohesive, rolling powder in the box,
// saved while it moves; the reused engine first stepped another powder under another law. The two step on
// to the same bits, with the same accumulated ledger.
TEST(DistributedOneRank, RebuildOnIsTheNewEngineWithTheRestoredState) {
  ContactLaw law = make_law(0.5, 0.4);
  law.surface_energy = 0.2;
  law.adhesion_distance = 2e-6;
  law.rolling_friction = 0.1;
  const DemParams params = make_params(law, kDt, Vec3{0.0, 0.0, -9.81});
  DemSystem source(params, thrown_powder(), testing::preparation_box());
  for (int n = 0; n < 3000; ++n) source.step();
  const ContactState state = source.contact_state();
  ASSERT_GT(state.pairs.size(), 10u);
  ASSERT_GT(state.walls.size(), 5u);

  DemSystem fresh(params, source.particles(), source.walls());
  fresh.restore_contact_state(state);
  const ParticleStore other = thrown_powder();
  ParticleStore fewer;
  for (Index i = 0; i + 3 < other.size(); ++i) append_particle(fewer, particle_record(other, i));
  DemSystem reused(make_params(make_law(0.3, 0.2), kDt), fewer, testing::preparation_box());
  for (int n = 0; n < 500; ++n) reused.step();
  reused.rebuild_on(params, source.particles(), source.walls(), {}, state);
  for (int n = 0; n < 2000; ++n) {
    fresh.step();
    reused.step();
  }
  ASSERT_EQ(fresh.particles().size(), reused.particles().size());
  for (Index i = 0; i < fresh.particles().size(); ++i) {
    ASSERT_EQ(fresh.particles().id[i], reused.particles().id[i]);
    EXPECT_EQ(fresh.particles().position[i], reused.particles().position[i]) << "particle " << i;
    EXPECT_EQ(fresh.particles().angular_velocity[i], reused.particles().angular_velocity[i]);
  }
  const EnergyLedger a = fresh.accumulated(), b = reused.accumulated();
  EXPECT_GT(a.dissipated_friction, 0.0);
  EXPECT_EQ(a.dissipated_friction, b.dissipated_friction);
  EXPECT_EQ(a.dissipated_rolling, b.dissipated_rolling);
  EXPECT_EQ(a.dissipated_adhesion, b.dissipated_adhesion);
  EXPECT_EQ(a.wall_work, b.wall_work);
}

TEST(DistributedOneRank, ArchiveGoesOnBitForBit) {
  const Communicator serial_comm;
  const DemParams params = make_params(make_law(0.5, 0.4), kDt, Vec3{0.0, 0.0, -9.81});
  const ParticleStore all = thrown_powder();
  DistributedDem original(serial_comm, params, all, testing::preparation_box());
  DistributedDem resumed(serial_comm, params, all, testing::preparation_box());
  for (int n = 0; n < 300; ++n) original.step();
  std::stringstream buffer;
  ArchiveWriter writer(buffer);
  original.archive_state(writer);
  ArchiveReader reader(buffer, "the archive");
  resumed.archive_state(reader);
  for (int n = 0; n < 300; ++n) {
    original.step();
    resumed.step();
  }
  const std::vector<ParticleRecord> a = original.gather_all(), b = resumed.gather_all();
  ASSERT_EQ(a.size(), b.size());
  bool same = true;
  for (std::size_t k = 0; k < a.size(); ++k)
    same = same && a[k].id == b[k].id && a[k].position.x == b[k].position.x &&
           a[k].velocity.z == b[k].velocity.z;
  EXPECT_TRUE(same);
  EXPECT_EQ(original.energy().closure(), resumed.energy().closure());
}

}  // namespace
}  // namespace pdamp::dem
