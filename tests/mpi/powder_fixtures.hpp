#pragma once
// The powder of the MPI tests: a thrown powder in a closed box, and a rank's share of it.
#include <random>
#include <vector>

#include "../dem/dem_fixtures.hpp"
#include "core/communicator.hpp"
#include "dem/particle_exchange.hpp"

namespace pdamp::dem::testing {

inline constexpr double kDt = 5e-7;
inline const Vec3 kLo{0.0, 0.0, 0.0}, kHi{3e-3, 3e-3, 12e-3};

/// 4,000 spheres of radius 0.10 to 0.14 mm on a 0.3 mm grid in a closed 3 x 3 x 12 mm box, thrown at up to
/// 0.5 m/s under gravity: they collide within steps, and cross the ranks' borders within a few hundred.
inline ParticleStore thrown_powder() {
  std::mt19937_64 rng(31u);
  std::uniform_real_distribution<double> radius(1.0e-4, 1.4e-4), speed(-0.5, 0.5), spin(-200.0, 200.0);
  std::vector<ParticleInit> inits;
  for (int k = 0; k < 40; ++k) {
    for (int j = 0; j < 10; ++j) {
      for (int i = 0; i < 10; ++i) {
        ParticleInit p;
        p.id = 5 + 3 * inits.size();
        p.position = Vec3{1.5e-4 + 3e-4 * i, 1.5e-4 + 3e-4 * j, 1.5e-4 + 3e-4 * k};
        p.velocity = Vec3{speed(rng), speed(rng), speed(rng)};
        p.angular_velocity = Vec3{spin(rng), spin(rng), spin(rng)};
        p.radius = radius(rng);
        inits.push_back(p);
      }
    }
  }
  return make_store(inits);
}

/// This rank's part of the powder: every particle with index % size == rank, regardless of position.
inline ParticleStore share_of(const ParticleStore& all, const Communicator& comm) {
  ParticleStore share;
  for (Index i = 0; i < all.size(); ++i) {
    if (static_cast<int>(i) % comm.size() == comm.rank()) append_particle(share, particle_record(all, i));
  }
  return share;
}

}  // namespace pdamp::dem::testing
