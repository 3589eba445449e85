#include "dem/particles.hpp"

#include <numbers>

#include "core/error.hpp"

namespace pdamp::dem {

Index ParticleStore::add(const ParticleInit& init, double density) {
  PDAMP_REQUIRE(init.radius > 0.0, "particle {}: radius {} must be > 0", init.id, init.radius);
  PDAMP_REQUIRE(density > 0.0, "particle density {} must be > 0", density);
  const double r = init.radius;
  const double m = 4.0 / 3.0 * std::numbers::pi * density * r * r * r;
  position.push_back(init.position);
  velocity.push_back(init.velocity);
  angular_velocity.push_back(init.angular_velocity);
  force.push_back(Vec3{});
  torque.push_back(Vec3{});
  radius.push_back(r);
  mass.push_back(m);
  inverse_mass.push_back(init.kinematic ? 0.0 : 1.0 / m);
  inverse_inertia.push_back(init.kinematic ? 0.0 : 1.0 / (0.4 * m * r * r));
  id.push_back(init.id);
  kinematic.push_back(init.kinematic ? 1 : 0);
  return size() - 1;
}

void ParticleStore::reserve(std::size_t n) {
  position.reserve(n);
  velocity.reserve(n);
  angular_velocity.reserve(n);
  force.reserve(n);
  torque.reserve(n);
  radius.reserve(n);
  mass.reserve(n);
  inverse_mass.reserve(n);
  inverse_inertia.reserve(n);
  id.reserve(n);
  kinematic.reserve(n);
}

}  // namespace pdamp::dem
