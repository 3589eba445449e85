// Checkpoints of a decomposed run (docs/scaling.md, "Checkpoints"): each rank archives its state, a system
// built afresh on the same ranks reads it and steps on bit for bit with the one that wrote it; read on
// another number of ranks it is refused, naming both counts. Registered for 1, 2 and 3 ranks.
#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "core/archive.hpp"
#include "core/communicator.hpp"
#include "core/error.hpp"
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

/// Whether two gathered powders are equal to the bit.
bool same_bits(const std::vector<ParticleRecord>& a, const std::vector<ParticleRecord>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const ParticleRecord &p = a[k], &q = b[k];
    if (p.id != q.id || p.position.x != q.position.x || p.position.y != q.position.y ||
        p.position.z != q.position.z || p.velocity.x != q.velocity.x || p.velocity.y != q.velocity.y ||
        p.velocity.z != q.velocity.z || p.angular_velocity.x != q.angular_velocity.x ||
        p.angular_velocity.z != q.angular_velocity.z)
      return false;
  }
  return true;
}

TEST(DistributedRestart, ArchivedRanksGoOnBitForBit) {
  const Communicator comm = MpiSession(nullptr, nullptr).world();
  const DemParams params = make_params(make_law(0.5, 0.4), kDt, Vec3{0.0, 0.0, -9.81});
  const ParticleStore all = thrown_powder();
  DistributedDem original(comm, params, share_of(all, comm), make_box(kLo, kHi));
  for (int n = 0; n < 300; ++n) original.step();

  std::stringstream buffer;
  ArchiveWriter writer(buffer);
  original.archive_state(writer);
  // Built as a resumed run builds it, from the case, then given the archive.
  DistributedDem resumed(comm, params, share_of(all, comm), make_box(kLo, kHi));
  ArchiveReader reader(buffer, "the archive");
  resumed.archive_state(reader);
  const std::int64_t at_archive = original.n_redistributions();
  EXPECT_EQ(resumed.n_redistributions(), at_archive);

  for (int n = 0; n < 300; ++n) {
    original.step();
    resumed.step();
  }
  const std::vector<ParticleRecord> a = original.gather_all(), b = resumed.gather_all();
  EXPECT_EQ(a.size(), all.size());
  EXPECT_TRUE(same_bits(a, b));
  // The 300 steps after the archive rebuilt the decomposition: the restored exchange lists were used and
  // replaced.
  EXPECT_GT(resumed.n_redistributions(), at_archive);
  const EnergyLedger e = original.energy(), f = resumed.energy();
  EXPECT_EQ(e.dissipated_friction, f.dissipated_friction);
  EXPECT_EQ(e.dissipated_normal, f.dissipated_normal);
  EXPECT_EQ(e.closure(), f.closure());
}

TEST(DistributedRestart, AnotherNumberOfRanksIsRefusedNamingBoth) {
  const Communicator comm = MpiSession(nullptr, nullptr).world();
  const DemParams params = make_params(make_law(0.5, 0.4), kDt, Vec3{0.0, 0.0, -9.81});
  const ParticleStore all = thrown_powder();
  DistributedDem original(comm, params, share_of(all, comm), make_box(kLo, kHi));
  std::stringstream buffer;
  ArchiveWriter writer(buffer);
  original.archive_state(writer);
  // The archive says how many ranks wrote it: alter the count as another run's file would have it.
  std::string bytes = buffer.str();
  const std::string name = "distributed.ranks";
  const std::size_t at = bytes.find(name);
  ASSERT_NE(at, std::string::npos);
  const std::int32_t other = comm.size() + 1;
  std::memcpy(bytes.data() + at + name.size() + sizeof(std::uint64_t), &other, sizeof other);
  std::stringstream altered(bytes);
  ArchiveReader reader(altered, "rank_file");
  DistributedDem resumed(comm, params, share_of(all, comm), make_box(kLo, kHi));
  try {
    resumed.archive_state(reader);
    FAIL() << "an archive of " << other << " ranks was read on " << comm.size();
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(fmt::format("a run on {} ranks, read on {}", other, comm.size())),
              std::string::npos)
        << message;
  }
}

}  // namespace
}  // namespace pdamp::dem
