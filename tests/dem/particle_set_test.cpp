// Changing the particle set of a running engine (DemSystem::add_particles, remove_particles): the survivors
// keep their pair and wall histories, the next step starts from consistent forces, and the energy ledger's
// closure is unchanged by the operation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "dem_fixtures.hpp"

namespace pdamp::dem {
namespace {

using testing::kDensity;
using testing::make_box;
using testing::make_law;
using testing::make_params;
using testing::make_store;

ParticleInit sphere(std::uint64_t id, Vec3 x, double r, Vec3 v = {}) {
  ParticleInit p;
  p.id = id;
  p.position = x;
  p.velocity = v;
  p.radius = r;
  return p;
}

/// A small bed: particles on a jittered grid in a 4 x 4 mm box under gravity, left to settle.
DemSystem settled_bed(ContactLaw law, int n_steps) {
  std::vector<ParticleInit> grid;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uint64_t id = 0;
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i)
        grid.push_back(sphere(
            id++,
            {0.0005 + 0.001 * i + 3e-5 * u(rng), 0.0005 + 0.001 * j + 3e-5 * u(rng), 0.0005 + 0.001 * k},
            0.00045 + 0.00004 * u(rng)));
  DemSystem system(make_params(law, 2.5e-6, {0, 0, -9.81}, 5e-5), make_store(grid),
                   make_box({0, 0, 0}, {0.004, 0.004, 0.02}, false, 0.4));
  for (int s = 0; s < n_steps; ++s) system.step();
  return system;
}

/// Force on the particle of the given id [N].
Vec3 force_of(const DemSystem& system, std::uint64_t id) {
  return system.particles().force[system.index_of(id)];
}

TEST(ParticleSet, RemovingAParticleKeepsTheOthersHistories) {
  // A settled, frictional bed holds tangential springs in its contacts. Removing one particle of its top
  // layer must leave every other contact as it was. The forces are recomputed at the current state after the
  // change (full-step velocities in the dashpots), so the reference is the same recomputation without a
  // removal (add_particles of nothing): the particles that did not touch the removed one get the same forces
  // to round-off, and the springs keep their energy but for the removed particle's contacts.
  DemSystem bed = settled_bed(make_law(0.4, 0.4), 20000);
  DemSystem reference = bed;
  reference.add_particles({});
  const std::uint64_t removed = 90;  // top layer
  const Index r = bed.index_of(removed);
  const ParticleStore& p = bed.particles();
  std::vector<std::uint64_t> untouched;
  for (Index i = 0; i < p.size(); ++i)
    if (i != r && norm(p.position[i] - p.position[r]) > p.radius[i] + p.radius[r] + 1e-4)
      untouched.push_back(p.id[i]);
  const double closure_before = bed.energy().closure();
  const double spring_before = bed.energy().tangential_spring;
  bed.remove_particles({removed});
  ASSERT_EQ(bed.particles().size(), 95u);
  EXPECT_EQ(bed.index_of(removed), bed.particles().size());
  double scale = 0.0, worst = 0.0;
  for (const std::uint64_t id : untouched) {
    scale = std::max(scale, norm(force_of(reference, id)));
    worst = std::max(worst, norm(force_of(bed, id) - force_of(reference, id)));
  }
  EXPECT_GT(scale, 0.0);
  EXPECT_LT(worst, 1e-12 * scale);
  EXPECT_GT(spring_before, 0.0);
  EXPECT_GT(bed.energy().tangential_spring, 0.8 * spring_before);
  EXPECT_LT(bed.energy().tangential_spring, 1.02 * spring_before);  // sliding springs re-capped at v_n
  EXPECT_NEAR(bed.energy().closure(), closure_before, 1e-15);
  for (int s = 0; s < 2000; ++s) bed.step();
  EXPECT_LT(std::abs(bed.energy().closure() - closure_before), 1e-3 * bed.energy().dissipated_total());
}

TEST(ParticleSet, AddedLayerFallsOntoTheBedAndTheLedgerStillCloses) {
  DemSystem bed = settled_bed(make_law(0.4, 0.4), 20000);
  double top = 0.0;
  for (Index i = 0; i < bed.particles().size(); ++i)
    top = std::max(top, bed.particles().position[i].z + bed.particles().radius[i]);
  const auto closure_before = bed.energy().closure();
  const double dissipated_before = bed.energy().dissipated_total();
  std::vector<ParticleInit> layer;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i)
      layer.push_back(
          sphere(1000 + 4 * j + i, {0.0005 + 0.001 * i, 0.0005 + 0.001 * j, top + 0.001}, 0.00045));
  bed.add_particles(layer);
  ASSERT_EQ(bed.particles().size(), 112u);
  EXPECT_NEAR(bed.energy().closure(), closure_before, 1e-15);
  for (int s = 0; s < 20000; ++s) bed.step();
  // The layer has landed: the new particles rest on the bed (below their start, above the old top's base).
  double lowest_new = 1.0;
  for (Index i = 0; i < bed.particles().size(); ++i)
    if (bed.particles().id[i] >= 1000) lowest_new = std::min(lowest_new, bed.particles().position[i].z);
  EXPECT_LT(lowest_new, top + 0.001 - 0.0003);
  EXPECT_GT(lowest_new, top - 0.002);
  const double dissipated = bed.energy().dissipated_total() - dissipated_before;
  EXPECT_GT(dissipated, 0.0);
  EXPECT_LT(std::abs(bed.energy().closure() - closure_before), 1e-3 * dissipated);
}

// Gravity switched off and on again (a preparation that compresses without weight): the ledger's closure is
// unchanged by each switch, the weightless bed presses on no wall, and with gravity back the walls carry its
// weight again.
TEST(ParticleSet, GravitySwitchedOffAndOnKeepsTheLedgerClosed) {
  DemSystem bed = settled_bed(make_law(0.4, 0.4), 20000);
  const auto closure_before = bed.energy().closure();
  const double dissipated_before = bed.energy().dissipated_total();
  auto carried = [&bed] {  // upward force of the walls on the particles [N]
    double f = 0.0;
    for (std::size_t w = 0; w < bed.walls().size(); ++w) f -= bed.wall_force(w).z;
    return f;
  };
  double weight = 0.0;
  for (Index i = 0; i < bed.particles().size(); ++i) weight += bed.particles().mass[i] * 9.81;
  bed.set_gravity(Vec3{});
  EXPECT_NEAR(bed.energy().closure(), closure_before, 1e-15);
  for (int s = 0; s < 10000; ++s) bed.step();
  EXPECT_LT(std::abs(carried()), 0.05 * weight);  // nothing to carry
  const auto closure_off = bed.energy().closure();
  bed.set_gravity(Vec3{0.0, 0.0, -9.81});
  EXPECT_NEAR(bed.energy().closure(), closure_off, 1e-15);
  for (int s = 0; s < 20000; ++s) bed.step();
  EXPECT_NEAR(carried(), weight, 0.05 * weight);
  const double dissipated = bed.energy().dissipated_total() - dissipated_before;
  EXPECT_GT(dissipated, 0.0);
  EXPECT_LT(std::abs(bed.energy().closure() - closure_before), 1e-3 * dissipated);
}

// A stiffer contact law and a shorter step switched in on a settled bed (a preparation that deposits with one
// stiffness and compresses with another): every tangential spring keeps its force, so its energy falls with
// k_T,old / k_T,new; the normal springs keep their overlaps, so theirs grows with k_N,new / k_N,old; the
// ledger's closure is unchanged by the switch. Resting under the stiffer law, the bed's overlaps shrink with
// k_N (linear springs under the same weight) and the floor still carries that weight. The bed must be at
// rest: a contact sliding under its dashpot's force is re-capped by the next evaluation, whatever the switch
// did.
TEST(ParticleSet, StiffnessSwitchKeepsEachSpringsForceAndTheLedgerClosed) {
  DemSystem bed = settled_bed(make_law(0.4, 0.4), 100000);
  const ContactLaw law = bed.params().law;
  const double dt = bed.params().dt;
  // The same state with its forces recomputed and no switch: the reference for the springs.
  DemSystem reference = bed;
  reference.add_particles({});
  const EnergyLedger before = reference.energy();
  const double overlap_before = bed.max_overlap();
  const double closure_before = bed.energy().closure();
  const double dissipated_before = bed.energy().dissipated_total();
  bed.set_stiffness(4.0 * law.normal_stiffness, 4.0 * law.tangential_stiffness, 0.5 * dt);
  EXPECT_EQ(bed.params().law.normal_stiffness, 4.0 * law.normal_stiffness);
  EXPECT_EQ(bed.params().dt, 0.5 * dt);
  EXPECT_NEAR(bed.energy().closure(), closure_before, 1e-15);
  ASSERT_GT(before.normal_spring, 0.0);
  ASSERT_GT(before.tangential_spring, 0.0);
  EXPECT_NEAR(bed.energy().normal_spring / before.normal_spring, 4.0, 1e-9);
  EXPECT_NEAR(bed.energy().tangential_spring / before.tangential_spring, 0.25, 1e-6);
  for (int s = 0; s < 40000; ++s) bed.step();  // 0.05 s at the new dt
  const double ratio = bed.max_overlap() / overlap_before;
  EXPECT_GT(ratio, 0.2);
  EXPECT_LT(ratio, 0.32);
  double weight = 0.0, carried = 0.0;
  for (Index i = 0; i < bed.particles().size(); ++i) weight += bed.particles().mass[i] * 9.81;
  for (std::size_t w = 0; w < bed.walls().size(); ++w) carried -= bed.wall_force(w).z;
  EXPECT_NEAR(carried, weight, 0.05 * weight);
  const double dissipated = bed.energy().dissipated_total() - dissipated_before;
  EXPECT_GT(dissipated, 0.0);
  EXPECT_LT(std::abs(bed.energy().closure() - closure_before), 1e-3 * dissipated);
  std::printf("largest overlap after / before the switch to 4 k_N: %.4f\n", ratio);
}

TEST(ParticleSet, StiffnessSwitchToTheSameValuesChangesNothing) {
  DemSystem bed = settled_bed(make_law(0.4, 0.4), 5000);
  DemSystem same = bed;
  same.set_stiffness(bed.params().law.normal_stiffness, bed.params().law.tangential_stiffness,
                     bed.params().dt);
  for (int s = 0; s < 500; ++s) bed.step(), same.step();
  for (Index i = 0; i < bed.particles().size(); ++i) {
    ASSERT_EQ(bed.particles().position[i], same.particles().position[i]) << "particle " << i;
    ASSERT_EQ(bed.particles().velocity[i], same.particles().velocity[i]) << "particle " << i;
  }
}

}  // namespace
}  // namespace pdamp::dem
