#pragma once
// Small builders shared by the DEM tests: a contact law from (k_N, e, mu, nu), and an axis-aligned box of
// walls.
#include <vector>

#include "dem/contact_law.hpp"
#include "dem/dem_system.hpp"

namespace pdamp::dem::testing {

inline constexpr double kDensity = 8000.0;
inline constexpr double kStiffness = 5642.0;

inline ContactLaw make_law(double restitution, double friction, double k_n = kStiffness, double nu = 0.27) {
  ContactLaw law;
  law.normal_stiffness = k_n;
  law.tangential_stiffness = tangential_stiffness_from_poisson(k_n, nu);
  law.damping_factor = damping_factor_from_restitution(restitution);
  law.friction = friction;
  return law;
}

inline DemParams make_params(const ContactLaw& law, double dt, Vec3 gravity = {}, double skin = 1e-4) {
  DemParams params;
  params.law = law;
  params.density = kDensity;
  params.gravity = gravity;
  params.dt = dt;
  params.skin = skin;
  return params;
}

inline PlaneWall make_wall(const char* name, Vec3 point, Vec3 normal, double friction = -1.0) {
  PlaneWall wall;
  wall.name = name;
  wall.point = point;
  wall.normal = normal;
  wall.friction = friction;
  return wall;
}

/// The six walls of the box [lo, hi], normals inwards; `top` false leaves it open.
inline std::vector<PlaneWall> make_box(Vec3 lo, Vec3 hi, bool top = true, double side_friction = -1.0) {
  std::vector<PlaneWall> walls = {
      make_wall("floor", lo, {0, 0, 1}),
      make_wall("x_min", lo, {1, 0, 0}, side_friction),
      make_wall("x_max", hi, {-1, 0, 0}, side_friction),
      make_wall("y_min", lo, {0, 1, 0}, side_friction),
      make_wall("y_max", hi, {0, -1, 0}, side_friction),
  };
  if (top) walls.push_back(make_wall("top", hi, {0, 0, -1}));
  return walls;
}

inline ParticleStore make_store(const std::vector<ParticleInit>& inits) {
  ParticleStore store;
  for (const ParticleInit& p : inits) store.add(p, kDensity);
  return store;
}

inline double sphere_mass(double r) {
  return 4.0 / 3.0 * 3.14159265358979323846 * kDensity * r * r * r;
}

}  // namespace pdamp::dem::testing
