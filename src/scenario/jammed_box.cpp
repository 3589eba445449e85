#include "scenario/jammed_box.hpp"

#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "scenario/dem_case.hpp"

namespace pdamp::scenario {

std::vector<dem::PlaneWall> box_walls(Vec3 lo, Vec3 hi) {
  const char* names[3][2] = {{"x_min", "x_max"}, {"y_min", "y_max"}, {"z_min", "z_max"}};
  std::vector<dem::PlaneWall> walls;
  for (int k = 0; k < 3; ++k) {
    Vec3 n;
    n[k] = 1.0;
    walls.push_back(dem::PlaneWall{names[k][0], lo, n, {}, -1.0});
    walls.push_back(dem::PlaneWall{names[k][1], hi, -n, {}, -1.0});
  }
  return walls;
}

JammedBox make_jammed_box(const JammedBoxParams& p, const std::function<void(double)>& progress) {
  const double r_max = p.distribution.largest_radius();
  const double pitch = 2.0 * r_max;
  const auto side_count = static_cast<std::size_t>(std::ceil(std::cbrt(static_cast<double>(p.count))));
  dem::GenerationParams gen;
  gen.distribution = p.distribution;
  gen.seed = p.seed;
  gen.arrangement = dem::Arrangement::grid;
  gen.region_min = {0, 0, 0};
  gen.region_max = Vec3{1, 1, 1} * (static_cast<double>(side_count) * pitch);
  gen.count = p.count;
  gen.random_velocity = 0.05;  // breaks the lattice's symmetry
  std::vector<dem::ParticleInit> particles = dem::generate_particles(gen);
  double volume = 0.0;
  for (const auto& q : particles) volume += 4.0 / 3.0 * std::numbers::pi * q.radius * q.radius * q.radius;
  // The lattice fills whole layers in x and y first, so the top is ragged: shrink to its actual height.
  double top = 0.0;
  for (const auto& q : particles) top = std::max(top, q.position.z + q.radius);
  const Vec3 lo0{0, 0, 0}, hi0{gen.region_max.x, gen.region_max.y, top};
  const double scale = std::cbrt(volume / p.packing_density / (hi0.x * hi0.y * hi0.z));
  PDAMP_REQUIRE(scale < 1.0, "jammed box: the loose lattice is already denser than {}", p.packing_density);
  const Vec3 centre = 0.5 * (lo0 + hi0);
  const Vec3 lo = centre + scale * (lo0 - centre), hi = centre + scale * (hi0 - centre);

  std::vector<dem::PlaneWall> walls = box_walls(lo0, hi0);
  for (dem::PlaneWall& w : walls) {
    const Vec3 target = dot(w.normal, Vec3{1, 1, 1}) > 0 ? lo : hi;
    w.motion.kind = dem::WallMotion::Kind::displacement_table;
    w.motion.times = {0.0, p.compression_time};
    w.motion.displacements = {Vec3{}, dot(target - w.point, w.normal) * w.normal};
  }
  dem::DemParams params = p.params;
  params.gravity = {};
  dem::ParticleStore store;
  for (const auto& q : particles) store.add(q, params.density);
  dem::DemSystem system(params, std::move(store), walls);
  const std::int64_t n_steps = step_count(p.compression_time + p.relaxation_time, params.dt);
  for (std::int64_t s = 0; s < n_steps; ++s) {
    system.step();
    if (progress && s % 500 == 0) progress(static_cast<double>(s) / static_cast<double>(n_steps));
  }
  JammedBox box;
  box.lo = lo;
  box.hi = hi;
  box.packing_density = volume / ((hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z));
  box.max_overlap = system.max_overlap();
  box.mean_coordination =
      2.0 * static_cast<double>(system.n_touching_contacts()) / static_cast<double>(p.count);
  const auto& s = system.particles();
  for (dem::Index i = 0; i < s.size(); ++i) {
    box.particles.push_back(dem::ParticleInit{s.id[i], s.position[i], {}, {}, s.radius[i], false});
  }
  return box;
}

}  // namespace pdamp::scenario
