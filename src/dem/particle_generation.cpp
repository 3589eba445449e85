#include "dem/particle_generation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "dem/neighbour_search.hpp"

namespace pdamp::dem {

double normal_cdf(double x) {
  return 0.5 * std::erfc(-x / std::numbers::sqrt2);
}

double normal_quantile(double p) {
  PDAMP_REQUIRE(p > 0.0 && p < 1.0, "normal_quantile: p = {} outside (0, 1)", p);
  double lo = -40.0, hi = 40.0;
  for (int iteration = 0; iteration < 200 && hi - lo > 1e-15 * std::max(1.0, std::abs(lo)); ++iteration) {
    const double mid = 0.5 * (lo + hi);
    (normal_cdf(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

RadiusSampler::RadiusSampler(const SizeDistribution& distribution, std::uint64_t seed)
    : distribution_(distribution), engine_(seed) {
  const SizeDistribution& d = distribution_;
  PDAMP_REQUIRE(d.d50 > 0.0, "distribution d50 {} must be > 0", d.d50);
  PDAMP_REQUIRE(d.sigma >= 0.0, "distribution sigma {} must be >= 0", d.sigma);
  if (d.sigma > 0.0) {
    PDAMP_REQUIRE(d.r_min > 0.0 && d.r_min < d.r_max, "distribution r_min {} must be > 0 and < r_max {}",
                  d.r_min, d.r_max);
    cdf_lo_ = normal_cdf(std::log(2.0 * d.r_min / d.d50) / d.sigma);
    cdf_hi_ = normal_cdf(std::log(2.0 * d.r_max / d.d50) / d.sigma);
    PDAMP_REQUIRE(cdf_hi_ - cdf_lo_ > 1e-12, "distribution: [r_min, r_max] = [{}, {}] holds no probability",
                  d.r_min, d.r_max);
  }
}

double RadiusSampler::uniform() {
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double RadiusSampler::operator()() {
  const SizeDistribution& d = distribution_;
  if (d.sigma == 0.0) return 0.5 * d.d50;
  double u = cdf_lo_ + (cdf_hi_ - cdf_lo_) * uniform();
  u = std::clamp(u, std::max(cdf_lo_, 1e-300), std::min(cdf_hi_, 1.0 - 1e-16));
  const double diameter = d.d50 * std::exp(d.sigma * normal_quantile(u));
  return std::clamp(0.5 * diameter, d.r_min, d.r_max);
}

std::size_t check_generation(const GenerationParams& params) {
  const double r_max = params.distribution.largest_radius();
  const Vec3 lo = params.region_min, hi = params.region_max;
  for (int k = 0; k < 3; ++k) {
    PDAMP_REQUIRE(hi[k] - lo[k] >= 2.0 * r_max,
                  "generation region: extent {} along axis {} is below one diameter {}", hi[k] - lo[k], k,
                  2.0 * r_max);
  }
  if (params.arrangement == Arrangement::random) {
    PDAMP_REQUIRE(params.count > 0, "generation: random arrangement needs a count > 0");
    return params.count;
  }
  const double pitch = 2.0 * r_max;
  std::size_t capacity = 1;
  for (int k = 0; k < 3; ++k) capacity *= static_cast<std::size_t>(std::floor((hi[k] - lo[k]) / pitch));
  const std::size_t count = params.count == 0 ? capacity : params.count;
  PDAMP_REQUIRE(count <= capacity,
                "generation: the region holds {} particles on a grid of pitch {}, {} requested", capacity,
                pitch, count);
  return count;
}

std::vector<ParticleInit> generate_particles(const GenerationParams& params) {
  const std::size_t count = check_generation(params);
  RadiusSampler sample(params.distribution, params.seed);
  const double r_max = params.distribution.largest_radius();
  const Vec3 lo = params.region_min, hi = params.region_max;
  std::vector<ParticleInit> out;
  auto random_velocity = [&]() {
    const double a = params.random_velocity;
    if (a == 0.0) return params.velocity;
    return params.velocity + Vec3{a * (2.0 * sample.uniform() - 1.0), a * (2.0 * sample.uniform() - 1.0),
                                  a * (2.0 * sample.uniform() - 1.0)};
  };

  if (params.arrangement == Arrangement::grid) {
    const double pitch = 2.0 * r_max;
    const std::size_t nx = static_cast<std::size_t>(std::floor((hi.x - lo.x) / pitch));
    const std::size_t ny = static_cast<std::size_t>(std::floor((hi.y - lo.y) / pitch));
    out.reserve(count);
    for (std::size_t c = 0; c < count; ++c) {
      const std::size_t ix = c % nx, iy = (c / nx) % ny, iz = c / (nx * ny);
      ParticleInit p;
      p.id = c;
      p.position = lo + Vec3{(static_cast<double>(ix) + 0.5) * pitch, (static_cast<double>(iy) + 0.5) * pitch,
                             (static_cast<double>(iz) + 0.5) * pitch};
      p.radius = sample();
      p.velocity = random_velocity();
      out.push_back(p);
    }
    return out;
  }

  // Random sequential addition, with a coarse grid of already placed particles for the overlap test.
  const std::size_t max_attempts = 1000 * params.count + 100000;
  const double cell = 2.0 * r_max;
  int dims[3];
  for (int k = 0; k < 3; ++k) dims[k] = std::max(1, static_cast<int>(std::floor((hi[k] - lo[k]) / cell)));
  std::vector<std::vector<std::size_t>> cells(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]);
  auto cell_of = [&](const Vec3& x, int k) {
    return std::clamp(static_cast<int>(std::floor((x[k] - lo[k]) / cell)), 0, dims[k] - 1);
  };
  std::size_t attempts = 0;
  while (out.size() < params.count) {
    PDAMP_REQUIRE(
        attempts++ < max_attempts,
        "generation: placed only {} of {} particles at random without overlap; enlarge the region or use "
        "the grid arrangement",
        out.size(), params.count);
    const double r = sample();
    Vec3 x;
    for (int k = 0; k < 3; ++k) x[k] = lo[k] + r + (hi[k] - lo[k] - 2.0 * r) * sample.uniform();
    const int cx = cell_of(x, 0), cy = cell_of(x, 1), cz = cell_of(x, 2);
    bool free = true;
    for (int z = std::max(cz - 1, 0); free && z <= std::min(cz + 1, dims[2] - 1); ++z)
      for (int y = std::max(cy - 1, 0); free && y <= std::min(cy + 1, dims[1] - 1); ++y)
        for (int xx = std::max(cx - 1, 0); free && xx <= std::min(cx + 1, dims[0] - 1); ++xx)
          for (std::size_t q : cells[(static_cast<std::size_t>(z) * dims[1] + y) * dims[0] + xx]) {
            const double reach = r + out[q].radius;
            if (norm2(out[q].position - x) < reach * reach) {
              free = false;
              break;
            }
          }
    if (!free) continue;
    ParticleInit p;
    p.id = out.size();
    p.position = x;
    p.radius = r;
    p.velocity = random_velocity();
    cells[(static_cast<std::size_t>(cz) * dims[1] + cy) * dims[0] + cx].push_back(out.size());
    out.push_back(p);
  }
  return out;
}

}  // namespace pdamp::dem
