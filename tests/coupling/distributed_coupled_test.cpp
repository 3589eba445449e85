// DistributedCoupledSystem on the serial communicator (one rank, the build without MPI): the coupled damper
// of the ranks' code path against CoupledSystem, bit for bit, single-rate and multi-rate, and its checkpoint
// archive. The same path on 2 and 3 ranks is tests/mpi/coupled_test.cpp; this one also runs under the
// sanitizers.
#include <gtest/gtest.h>

#include <optional>
#include <sstream>

#include "core/archive.hpp"
#include "core/communicator.hpp"
#include "coupling/distributed_coupled.hpp"
#include "thrown_box.hpp"

namespace pdamp::coupling {
namespace {

using testing::box_mesh;
using testing::box_structure;
using testing::dynamics;
using testing::kDensity;
using testing::powder_params;
using testing::serial_run;
using testing::thrown_powder;

/// The thrown box on the ranks' code path, on one process.
struct OneRank {
  Communicator comm;
  fem::Mesh mesh = box_mesh();
  fem::StructuralModel model{mesh, box_structure()};
  fem::StructuralDynamics structure;
  dem::DistributedDem powder;
  DistributedCoupledSystem system;
  std::int32_t monitor = mesh.single_node("monitor");

  explicit OneRank(const CouplingParams& cp)
      : structure(model, dynamics(cp.substeps)),
        powder(comm, powder_params(), store(), {}),
        system(comm, powder, &structure, make_interface(mesh, mesh.face_set("cavity")), cp) {}
  static dem::ParticleStore store() {
    dem::ParticleStore s;
    for (const auto& p : thrown_powder()) s.add(p, kDensity);
    return s;
  }
};

class OneRankDamper : public ::testing::TestWithParam<int> {};

TEST_P(OneRankDamper, EqualsTheOneProcessCouplingBitForBit) {
  CouplingParams cp;
  cp.substeps = GetParam();
  const int steps = 240 / cp.substeps;
  const testing::RunResult reference = serial_run(cp, steps);
  OneRank one(cp);
  bool same = true;
  for (int k = 0; k < steps; ++k) {
    one.system.step();
    same = same && one.structure.state().node_displacement(one.monitor).x == reference.monitor[k];
  }
  EXPECT_TRUE(same);
  ASSERT_GT(std::abs(reference.monitor.back()), 1e-8);
  EXPECT_GT(one.powder.n_redistributions(), 3);
  for (const dem::ParticleRecord& r : one.powder.gather_all()) {
    const Vec3 x = reference.position.at(r.id);
    EXPECT_TRUE(r.position.x == x.x && r.position.y == x.y && r.position.z == x.z) << "particle " << r.id;
  }
  // The state is the same to the bit; the ledger's accumulated terms are summed in another order (each
  // engine's since its redistribution, then the engines'), which moves their last digits.
  const dem::EnergyLedger e = one.system.powder_energy();
  EXPECT_NEAR(e.dissipated_friction, reference.ledger.dissipated_friction,
              1e-13 * reference.ledger.dissipated_friction);
  EXPECT_NEAR(e.closure(), reference.ledger.closure(), 1e-12 * reference.ledger.dissipated_total());
  EXPECT_EQ(one.system.interface_energy().work_on_structure, reference.interface.work_on_structure);
  EXPECT_EQ(one.system.statistics().n_iterations, reference.statistics.n_iterations);
  // A reduction per iteration and one for the initial state; as a list whenever fewer than three quarters of
  // the nodes carry a force.
  const InterfaceReductionStatistics& r = one.system.reduction_statistics();
  EXPECT_EQ(r.n_reductions, reference.statistics.n_iterations + 1);
  EXPECT_LE(r.bytes_sent, r.bytes_dense);
}

INSTANTIATE_TEST_SUITE_P(Substeps, OneRankDamper, ::testing::Values(1, 4));

TEST(OneRankDamperRestart, ArchiveGoesOnBitForBit) {
  const CouplingParams cp;
  OneRank original(cp), resumed(cp);
  for (int k = 0; k < 120; ++k) original.system.step();
  std::stringstream buffer;
  ArchiveWriter writer(buffer);
  original.system.archive_state(writer);
  ArchiveReader reader(buffer, "the archive");
  resumed.system.archive_state(reader);
  bool same = true;
  for (int k = 0; k < 120; ++k) {
    original.system.step();
    resumed.system.step();
    same = same && original.structure.state().node_displacement(original.monitor).x ==
                       resumed.structure.state().node_displacement(resumed.monitor).x;
  }
  EXPECT_TRUE(same);
  EXPECT_EQ(original.system.powder_energy().closure(), resumed.system.powder_energy().closure());
}

}  // namespace
}  // namespace pdamp::coupling
