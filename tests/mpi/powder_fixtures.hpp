#pragma once
// The powder of the MPI tests: a thrown powder in a closed box, and a rank's share of it.
#include <random>
#include <vector>

#include "../dem/dem_fixtures.hpp"
#include "core/communicator.hpp"
#include "dem/distributed_system.hpp"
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

/// The box of make_preparation_changes: thrown_powder's with the lid at 12.95 mm.
inline std::vector<PlaneWall> preparation_box() {
  return make_box(kLo, Vec3{kHi.x, kHi.y, 12.95e-3});
}

/// The changes a preparation makes between steps, made on the serial engine and on the decomposed powder
/// alike, with `run(steps)` stepping both between them: every fifth particle of the lower half removed, a
/// layer of 100 rained on top, gravity off, the friction lowered, the stiffness doubled with dt / sqrt 2, the
/// lid lowered.
template <class Run>
void make_preparation_changes(DemSystem& serial, DistributedDem& distributed, const ContactLaw& start,
                              const ParticleStore& all, Run run) {
  run(150);
  // Every fifth particle of the lower half goes; a layer of 100 new ones comes in above the powder.
  std::vector<std::uint64_t> gone;
  for (Index i = 0; i < all.size(); i += 5)
    if (all.position[i].z < 6e-3) gone.push_back(all.id[i]);
  serial.remove_particles(gone);
  distributed.remove_particles(gone);
  run(150);
  std::vector<ParticleInit> layer;
  for (int j = 0; j < 10; ++j)
    for (int i = 0; i < 10; ++i) {
      ParticleInit p;
      p.id = 100000 + layer.size();
      p.position = Vec3{1.5e-4 + 3e-4 * i, 1.5e-4 + 3e-4 * j, 12.75e-3};
      p.velocity = Vec3{0.0, 0.0, -0.3};
      p.radius = 1.2e-4;
      layer.push_back(p);
    }
  serial.add_particles(layer);
  distributed.add_particles(layer);
  run(150);
  serial.set_gravity(Vec3{});
  distributed.set_gravity(Vec3{});
  ContactLaw law = start;
  law.friction = 0.2;
  serial.set_contact_law(law);
  distributed.set_contact_law(law);
  run(150);
  serial.set_stiffness(2.0 * law.normal_stiffness, 2.0 * law.tangential_stiffness, kDt / std::sqrt(2.0));
  distributed.set_stiffness(2.0 * law.normal_stiffness, 2.0 * law.tangential_stiffness, kDt / std::sqrt(2.0));
  run(150);
  WallMotion down;  // from now on, at 2 m/s
  down.kind = WallMotion::Kind::displacement_table;
  down.times = {serial.time(), serial.time() + 1e-3};
  down.displacements = {Vec3{}, Vec3{0.0, 0.0, -2e-3}};
  serial.set_wall_motion(5, down);
  distributed.set_wall_motion(5, down);
  run(300);
}

}  // namespace pdamp::dem::testing
