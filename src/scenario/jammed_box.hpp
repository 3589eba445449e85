#pragma once
// A dense, jammed powder in a box, made by isotropic compression: particles on a loose grid, the six walls
// moving inwards until the box holds the target packing density, then relaxation with the walls held. Gravity
// is off while compressing, so the packing is homogeneous. Used by the DEM benchmark and the LAMMPS
// comparison.
#include <cstdint>
#include <functional>
#include <vector>

#include "dem/dem_system.hpp"
#include "dem/particle_generation.hpp"

namespace pdamp::scenario {

struct JammedBoxParams {
  std::size_t count = 32000;
  dem::SizeDistribution distribution;
  double packing_density = 0.58;  ///< particle volume / box volume at the end
  std::uint64_t seed = 1;
  dem::DemParams params;           ///< contact law, density, dt, skin, threads (gravity is ignored)
  double compression_time = 0.03;  ///< [s]
  double relaxation_time = 0.01;   ///< [s]
};

struct JammedBox {
  std::vector<dem::ParticleInit> particles;  ///< at rest
  Vec3 lo, hi;                               ///< the box
  double packing_density = 0.0;
  double max_overlap = 0.0;
  double mean_coordination = 0.0;
};

JammedBox make_jammed_box(const JammedBoxParams& params, const std::function<void(double)>& progress = {});

/// The six inward-facing walls of the box [lo, hi].
std::vector<dem::PlaneWall> box_walls(Vec3 lo, Vec3 hi);

}  // namespace pdamp::scenario
