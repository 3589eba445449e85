// The coupled damper with its powder on 1, 2 and 3 ranks against the one-process CoupledSystem
// (docs/scaling.md): a clamped box whose cavity holds a thrown powder, bent by a side load. Every rank also
// runs the whole case in one process; the monitor history, the particles and the energies are compared.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <random>
#include <sstream>

#include "../coupling/thrown_box.hpp"
#include "core/archive.hpp"
#include "core/communicator.hpp"
#include "coupling/coupled_system.hpp"
#include "coupling/distributed_coupled.hpp"
#include "dem/distributed_system.hpp"
#include "fem/mesh.hpp"

namespace pdamp::coupling {
namespace {

using testing::box_mesh;
using testing::box_structure;
using testing::dynamics;
using testing::kDensity;
using testing::powder_params;
using testing::RunResult;
using testing::serial_run;
using testing::thrown_powder;

struct Variant {
  int substeps;
  dem::Decomposition::Layout layout;
  int axis;
};

class DistributedDamper : public ::testing::TestWithParam<Variant> {};

TEST_P(DistributedDamper, FollowsTheOneProcessRun) {
  const Communicator comm = MpiSession(nullptr, nullptr).world();
  CouplingParams cp;
  cp.substeps = GetParam().substeps;
  dem::DecompositionParams layout;
  layout.layout = GetParam().layout;
  layout.axis = GetParam().axis;
  const int steps = 600 / cp.substeps;
  const RunResult serial = serial_run(cp, steps);

  // The same case with the powder on the ranks and the structure on rank 0.
  const fem::Mesh mesh = box_mesh();
  std::optional<fem::StructuralModel> model;
  std::optional<fem::StructuralDynamics> structure;
  if (comm.rank() == 0) {
    model.emplace(mesh, box_structure());
    structure.emplace(*model, dynamics(cp.substeps));
  }
  const std::vector<dem::ParticleInit> all = thrown_powder();
  dem::ParticleStore share;
  for (std::size_t k = 0; k < all.size(); ++k)
    if (static_cast<int>(k) % comm.size() == comm.rank()) share.add(all[k], kDensity);
  dem::DistributedDem powder(comm, powder_params(), share, {}, layout);
  DistributedCoupledSystem system(comm, powder, comm.rank() == 0 ? &*structure : nullptr,
                                  make_interface(mesh, mesh.face_set("cavity")), cp);
  const std::int32_t monitor = mesh.single_node("monitor");
  std::vector<double> history;
  for (int k = 0; k < steps; ++k) {
    system.step();
    if (comm.rank() == 0) history.push_back(structure->state().node_displacement(monitor).x);
  }
  const dem::EnergyLedger e = system.powder_energy(), s = serial.ledger;
  const InterfaceEnergy w = system.interface_energy();
  const std::int64_t moved = comm.sum(system.n_face_contacts_moved());
  const CouplingStatistics& st = system.statistics();

  double position = 0.0;
  std::size_t n_found = 0;
  for (const dem::ParticleRecord& r : powder.gather_all()) {
    position = std::max(position, norm(r.position - serial.position.at(r.id)));
    ++n_found;
  }
  EXPECT_EQ(n_found, all.size());
  // The powder moved, hit the walls, and dissipated; the structure bent.
  ASSERT_GT(s.dissipated_friction, 0.0);
  ASSERT_GT(std::abs(serial.interface.work_on_particles), 0.0);
  EXPECT_GT(powder.n_redistributions(), 3);
  // Across the slabs of axis x, particles sliding along the y walls change rank with their face contacts
  // (measured: 4 on 2 ranks, 8 to 11 on 3); without them the runs part at 1e-5 of the friction energy.
  if (comm.size() > 1 && layout.layout == dem::Decomposition::Layout::kSlabs && layout.axis == 0) {
    EXPECT_GT(moved, 2) << "too few particles took their face contacts to another rank";
  }
  EXPECT_EQ(st.n_iterations, serial.statistics.n_iterations);

  if (comm.rank() == 0) {
    double amplitude = 0.0, worst = 0.0;
    bool bitwise = true;
    for (std::size_t k = 0; k < history.size(); ++k) {
      amplitude = std::max(amplitude, std::abs(serial.monitor[k]));
      worst = std::max(worst, std::abs(history[k] - serial.monitor[k]));
      bitwise = bitwise && history[k] == serial.monitor[k];
    }
    std::printf(
        "%d ranks, %d substeps, layout %d axis %d: monitor deviation %.3e of %.3e m, particle positions %.3e "
        "m; friction "
        "%.9e J (one process %.9e J), interface work on the particles %.9e J (%.9e J); %lld "
        "redistributions, %lld particles took face contacts to another rank; %.3f iterations/step\n",
        comm.size(), cp.substeps, static_cast<int>(layout.layout), layout.axis, worst, amplitude, position,
        e.dissipated_friction, s.dissipated_friction, w.work_on_particles, serial.interface.work_on_particles,
        static_cast<long long>(powder.n_redistributions()), static_cast<long long>(moved),
        st.mean_iterations());
    ASSERT_GT(amplitude, 1e-7);
    // One rank is the one-process run: the same sums in the same order.
    if (comm.size() == 1) {
      EXPECT_TRUE(bitwise);
    }
    // On more ranks the particles' and the nodes' forces are summed in another order: rounding, which the
    // collisions amplify.
    EXPECT_LT(worst, 1e-9 * amplitude);
  }
  EXPECT_LT(position, 1e-12);
  EXPECT_NEAR(e.dissipated_friction, s.dissipated_friction, 1e-8 * s.dissipated_friction);
  EXPECT_NEAR(e.dissipated_normal, s.dissipated_normal, 1e-8 * s.dissipated_normal);
  EXPECT_NEAR(w.work_on_particles, serial.interface.work_on_particles,
              1e-8 * std::abs(serial.interface.work_on_particles));
  EXPECT_NEAR(w.work_on_structure, serial.interface.work_on_structure,
              1e-8 * std::abs(serial.interface.work_on_structure));
  EXPECT_LT(std::abs(e.closure() - s.closure()), 1e-8 * s.dissipated_total());
}

// Slabs along the cavity's long axis (z), as pdamp run lays them out; slabs across it (x), whose borders the
// particles sliding along the y walls cross with their face contacts; recursive bisection; multi-rate steps.
// A checkpoint of the coupled damper on the ranks: each rank's archive read by a system built afresh from the
// case on the same ranks, which then steps on bit for bit with the one that wrote it.
TEST(DistributedDamperRestart, ArchivedRanksGoOnBitForBit) {
  const Communicator comm = MpiSession(nullptr, nullptr).world();
  const bool root = comm.rank() == 0;
  CouplingParams cp;
  const fem::Mesh mesh = box_mesh();
  const std::int32_t monitor = mesh.single_node("monitor");
  dem::DecompositionParams layout;
  layout.axis = 0;  // across the y walls, so that face contacts change rank
  struct Case {
    std::optional<fem::StructuralModel> model;
    std::optional<fem::StructuralDynamics> structure;
    std::optional<dem::DistributedDem> powder;
    std::optional<DistributedCoupledSystem> system;
  };
  auto build = [&](Case& c) {
    if (root) {
      c.model.emplace(mesh, box_structure());
      c.structure.emplace(*c.model, dynamics(1));
    }
    const std::vector<dem::ParticleInit> all = thrown_powder();
    dem::ParticleStore share;
    for (std::size_t k = 0; k < all.size(); ++k)
      if (static_cast<int>(k) % comm.size() == comm.rank()) share.add(all[k], kDensity);
    c.powder.emplace(comm, powder_params(), share, std::vector<dem::PlaneWall>{}, layout);
    c.system.emplace(comm, *c.powder, root ? &*c.structure : nullptr,
                     make_interface(mesh, mesh.face_set("cavity")), cp);
  };
  Case original, resumed;
  build(original);
  for (int k = 0; k < 250; ++k) original.system->step();
  std::stringstream buffer;
  ArchiveWriter writer(buffer);
  original.system->archive_state(writer);
  build(resumed);
  ArchiveReader reader(buffer, "the archive");
  resumed.system->archive_state(reader);
  const std::int64_t at_archive = original.powder->n_redistributions();
  bool same_monitor = true;
  for (int k = 0; k < 250; ++k) {
    original.system->step();
    resumed.system->step();
    if (root)
      same_monitor = same_monitor && original.structure->state().node_displacement(monitor).x ==
                                         resumed.structure->state().node_displacement(monitor).x;
  }
  EXPECT_TRUE(same_monitor);
  EXPECT_GT(resumed.powder->n_redistributions(), at_archive);
  const std::vector<dem::ParticleRecord> a = original.powder->gather_all(), b = resumed.powder->gather_all();
  ASSERT_EQ(a.size(), b.size());
  bool same_particles = true;
  for (std::size_t k = 0; k < a.size(); ++k)
    same_particles = same_particles && a[k].id == b[k].id && a[k].position.x == b[k].position.x &&
                     a[k].position.z == b[k].position.z && a[k].velocity.y == b[k].velocity.y;
  EXPECT_TRUE(same_particles);
  const dem::EnergyLedger e = original.system->powder_energy(), f = resumed.system->powder_energy();
  EXPECT_EQ(e.dissipated_friction, f.dissipated_friction);
  EXPECT_EQ(e.closure(), f.closure());
  EXPECT_EQ(original.system->statistics().n_iterations, resumed.system->statistics().n_iterations);
}

INSTANTIATE_TEST_SUITE_P(Layouts, DistributedDamper,
                         ::testing::Values(Variant{1, dem::Decomposition::Layout::kSlabs, 2},
                                           Variant{1, dem::Decomposition::Layout::kSlabs, 0},
                                           Variant{1, dem::Decomposition::Layout::kBisection, 2},
                                           Variant{4, dem::Decomposition::Layout::kSlabs, 0}));

}  // namespace
}  // namespace pdamp::coupling
