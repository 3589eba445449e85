#pragma once
// Particle storage as structure of arrays: one contiguous vector per property, indexed by a 32-bit local
// index. Stable ids are kept separately so that a later domain decomposition can migrate, reorder and ghost
// particles without renaming them.
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace pdamp::dem {

using Index = std::uint32_t;
inline constexpr Index kNoIndex = ~Index{0};

/// The state and constants of one particle, used to add particles and in tests.
struct ParticleInit {
  std::uint64_t id = 0;
  Vec3 position;
  Vec3 velocity;
  Vec3 angular_velocity;
  double radius = 0.0;
  bool kinematic = false;  ///< keeps its velocity whatever the forces (a driven body)
};

class ParticleStore {
 public:
  /// Adds a sphere of the given radius and material density: m = 4/3 pi rho r^3, I = 0.4 m r^2.
  Index add(const ParticleInit& init, double density);

  Index size() const { return static_cast<Index>(radius.size()); }
  void reserve(std::size_t n);
  /// Reorders every array: the particle at new index k is the one at old index order[k].
  void permute(const std::vector<Index>& order);

  // State.
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;
  std::vector<Vec3> angular_velocity;
  std::vector<Vec3> force;   ///< total force at the current positions
  std::vector<Vec3> torque;  ///< total torque
  // Constants.
  std::vector<double> radius;
  std::vector<double> mass;
  std::vector<double> inverse_mass;     ///< 0 for kinematic particles
  std::vector<double> inverse_inertia;  ///< 0 for kinematic particles
  std::vector<std::uint64_t> id;
  std::vector<std::uint8_t> kinematic;

  /// Every array, in order (core/archive.hpp).
  template <class Archive>
  void archive_state(Archive& a) {
    a("particle.position", position), a("particle.velocity", velocity);
    a("particle.angular_velocity", angular_velocity), a("particle.force", force),
        a("particle.torque", torque);
    a("particle.radius", radius), a("particle.mass", mass), a("particle.inverse_mass", inverse_mass);
    a("particle.inverse_inertia", inverse_inertia), a("particle.id", id), a("particle.kinematic", kinematic);
  }
};

/// Index of the first particle whose position, velocity or angular velocity is not finite, or size() if
/// every one is (a run stops there, docs/reliability.md).
Index first_non_finite(const ParticleStore& particles);

}  // namespace pdamp::dem
