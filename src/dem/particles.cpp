#include "dem/particles.hpp"

#include <cmath>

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

namespace {
template <typename T>
void apply(std::vector<T>& values, const std::vector<Index>& order, std::vector<T>& scratch) {
  scratch.resize(values.size());
  for (std::size_t k = 0; k < order.size(); ++k) scratch[k] = values[order[k]];
  values.swap(scratch);
}
}  // namespace

void ParticleStore::permute(const std::vector<Index>& order) {
  std::vector<Vec3> vectors;
  apply(position, order, vectors);
  apply(velocity, order, vectors);
  apply(angular_velocity, order, vectors);
  apply(force, order, vectors);
  apply(torque, order, vectors);
  std::vector<double> scalars;
  apply(radius, order, scalars);
  apply(mass, order, scalars);
  apply(inverse_mass, order, scalars);
  apply(inverse_inertia, order, scalars);
  std::vector<std::uint64_t> ids;
  apply(id, order, ids);
  std::vector<std::uint8_t> flags;
  apply(kinematic, order, flags);
}

Index first_non_finite(const ParticleStore& particles) {
  auto finite = [](const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
  for (Index i = 0; i < particles.size(); ++i) {
    if (!finite(particles.position[i]) || !finite(particles.velocity[i]) ||
        !finite(particles.angular_velocity[i]))
      return i;
  }
  return particles.size();
}

}  // namespace pdamp::dem
