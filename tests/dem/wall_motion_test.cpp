// A wall's prescribed motion replaced during a run (DemSystem::set_wall_motion), as the compression plate of
// packing preparation is started once the powder has settled.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "dem/dem_system.hpp"
#include "dem_fixtures.hpp"

namespace {

using namespace pdamp;
using namespace pdamp::dem;
using namespace pdamp::dem::testing;

TEST(WallMotion, PlateStartedLaterSqueezesASphereOntoTheFloorToTheStaticOverlaps) {
  // One sphere (r = 0.5 mm) on the floor under gravity, a plate 1.2 mm above the floor, at rest. After 1 ms
  // the plate moves down to 0.99 mm in 1 ms. At rest the overlaps satisfy delta_floor + delta_plate = 2 r -
  // z_plate and k delta_floor = k delta_plate + m g, so the plate carries k (2 r - z_plate - m g / k) / 2.
  const double r = 0.5e-3, z_plate = 0.99e-3, g = 9.81;
  const ContactLaw law = make_law(0.4, 0.4);
  std::vector<PlaneWall> walls = {make_wall("floor", {0, 0, 0}, {0, 0, 1}),
                                  make_wall("plate", {0, 0, 1.2e-3}, {0, 0, -1})};
  ParticleInit sphere;
  sphere.position = {0, 0, r};
  sphere.radius = r;
  DemSystem system(make_params(law, 2.5e-6, {0, 0, -g}), make_store({sphere}), walls);
  for (int s = 0; s < 400; ++s) system.step();
  EXPECT_EQ(system.wall_force(1), Vec3{}) << "the plate has not touched the sphere yet";

  WallMotion down;
  down.kind = WallMotion::Kind::displacement_table;
  down.times = {system.time(), system.time() + 1e-3};
  down.displacements = {Vec3{}, Vec3{0, 0, z_plate - 1.2e-3}};
  system.set_wall_motion(1, down);
  for (int s = 0; s < 4000; ++s) system.step();
  EXPECT_NEAR(system.walls()[1].point_at(system.time()).z, z_plate, 1e-15);
  const double k = law.normal_stiffness, m = sphere_mass(r);
  const double expected = 0.5 * k * (2.0 * r - z_plate - m * g / k);
  EXPECT_NEAR(system.wall_force(1).z, expected, 1e-6 * expected);
  EXPECT_NEAR(-system.wall_force(0).z, expected + m * g, 1e-6 * expected);
}

TEST(WallMotion, ReplacementThatWouldMakeTheWallJumpIsRefused) {
  const ContactLaw law = make_law(0.4, 0.4);
  ParticleInit sphere;
  sphere.position = {0, 0, 1e-3};
  sphere.radius = 0.5e-3;
  DemSystem system(make_params(law, 2.5e-6), make_store({sphere}),
                   {make_wall("floor", {0, 0, 0}, {0, 0, 1})});
  for (int s = 0; s < 10; ++s) system.step();
  WallMotion jump;
  jump.kind = WallMotion::Kind::velocity;  // d(t) = v t is 2.5e-8 m away from the fixed wall at t = 25 us
  jump.velocity = {0, 0, 1e-3};
  EXPECT_THROW(system.set_wall_motion(0, jump), Error);
  EXPECT_THROW(system.set_wall_motion(1, WallMotion{}), Error) << "there is no wall 1";
}

}  // namespace
