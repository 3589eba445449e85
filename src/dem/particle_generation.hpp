#pragma once
// Generated particle sets: sizes from a truncated log-normal distribution of the diameter (docs/model.md
// section 2), placed on a Cartesian grid or at random without overlap in a box. Everything is driven by one
// seed, with a portable generator (std::mt19937_64 and our own transforms), so the same seed gives the same
// particles on every platform.
#include <cstdint>
#include <random>
#include <vector>

#include "core/vec3.hpp"
#include "dem/particles.hpp"

namespace pdamp::dem {

/// Log-normal diameter distribution: ln D ~ N(ln D50, sigma^2), truncated to radii [r_min, r_max].
struct SizeDistribution {
  double d50 = 0.0;    ///< median diameter [m]
  double sigma = 0.0;  ///< shape, the standard deviation of ln D [-]; 0 gives monodisperse D50
  double r_min = 0.0;  ///< smallest radius [m]
  double r_max = 0.0;  ///< largest radius [m]

  /// The smallest and largest radius drawn: the cut-offs, or D50 / 2 for a monodisperse powder (sigma 0).
  double smallest_radius() const { return sigma > 0.0 ? r_min : 0.5 * d50; }
  double largest_radius() const { return sigma > 0.0 ? r_max : 0.5 * d50; }
};

/// Draws radii by inverse transform: u uniform on (F(2 r_min), F(2 r_max)), D = exp(ln D50 + sigma
/// Phi^-1(u)).
class RadiusSampler {
 public:
  RadiusSampler(const SizeDistribution& distribution, std::uint64_t seed);
  double operator()();
  double uniform();  ///< on [0, 1), 53 random bits

 private:
  SizeDistribution distribution_;
  std::mt19937_64 engine_;
  double cdf_lo_ = 0.0, cdf_hi_ = 1.0;
};

/// Standard normal cumulative distribution and its inverse (bisection to round-off: robust, fast enough).
double normal_cdf(double x);
double normal_quantile(double p);

enum class Arrangement { grid, random };

struct GenerationParams {
  SizeDistribution distribution;
  std::uint64_t seed = 1;
  Arrangement arrangement = Arrangement::grid;
  Vec3 region_min, region_max;   ///< particles lie entirely inside
  std::size_t count = 0;         ///< 0: as many as the region holds (grid only)
  Vec3 velocity;                 ///< initial velocity of all particles
  double random_velocity = 0.0;  ///< plus a uniform random component in [-a, a] per axis [m/s]
};

/// The refusals `generate_particles` makes before it draws anything (a region thinner than one diameter, a
/// grid count beyond the lattice's sites), and the count it will make; cheap, for `pdamp check`. A random
/// placement can still fail later, when the region cannot hold the count.
std::size_t check_generation(const GenerationParams& params);

/// Generates the particles. Grid: cubic lattice of pitch 2 r_max, filled in x, then y, then z. Random: random
/// sequential addition without overlap. Throws when the region cannot hold the requested count.
std::vector<ParticleInit> generate_particles(const GenerationParams& params);

}  // namespace pdamp::dem
