#include "scenario/estimate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>

#include "core/error.hpp"

namespace pdamp::scenario {

double mean_particle_volume(const dem::SizeDistribution& d) {
  const double r_lo = d.smallest_radius(), r_hi = d.largest_radius();
  if (d.sigma <= 0.0 || r_hi <= r_lo) return 4.0 / 3.0 * std::numbers::pi * r_lo * r_lo * r_lo;
  // ln(2 r / D50) / sigma = z is standard normal, truncated to [z_lo, z_hi]: E[r^3] by Simpson's rule in z.
  const double z_lo = std::log(2.0 * r_lo / d.d50) / d.sigma, z_hi = std::log(2.0 * r_hi / d.d50) / d.sigma;
  constexpr int kIntervals = 2000;  // even
  const double h = (z_hi - z_lo) / kIntervals;
  double moment = 0.0, weight = 0.0;
  for (int k = 0; k <= kIntervals; ++k) {
    const double z = z_lo + k * h;
    const double simpson = (k == 0 || k == kIntervals) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
    const double density = std::exp(-0.5 * z * z);
    const double r = 0.5 * d.d50 * std::exp(d.sigma * z);
    moment += simpson * density * r * r * r;
    weight += simpson * density;
  }
  return 4.0 / 3.0 * std::numbers::pi * moment / weight;
}

std::size_t estimated_count(const dem::GenerationParams& g) {
  if (g.arrangement == dem::Arrangement::random) return g.count;
  const double pitch = 2.0 * g.distribution.largest_radius();
  double sites = 1.0;
  for (int k = 0; k < 3; ++k) sites *= std::max(0.0, std::floor((g.region_max[k] - g.region_min[k]) / pitch));
  const double cap = static_cast<double>(std::numeric_limits<std::size_t>::max() / 2);
  const std::size_t lattice = static_cast<std::size_t>(std::min(sites, cap));
  return g.count > 0 ? std::min(g.count, lattice) : lattice;
}

Estimate estimate_run(double particles, double steps, double dofs, int threads) {
  Estimate e;
  e.particles = particles;
  e.steps = steps;
  e.dofs = dofs;
  e.memory_bytes = kBytesBase + particles * kBytesPerParticle + dofs * kBytesPerDof;
  const double t = std::max(1, threads);
  e.seconds_per_step =
      particles / (kParticleStepsPerSecondPerThread * t) + dofs / (kDofStepsPerSecondPerThread * t);
  // A coupled step adds the face contacts and the coupling iterations to its two parts.
  if (particles > 0.0 && dofs > 0.0) e.seconds_per_step *= kCoupledStepFactor;
  e.wall_seconds = steps * e.seconds_per_step;
  return e;
}

namespace {
std::string duration_text(double s) {
  if (s < 120.0) return fmt::format("{:.0f} s", s);
  if (s < 7200.0) return fmt::format("{:.1f} min", s / 60.0);
  if (s < 172800.0) return fmt::format("{:.1f} h", s / 3600.0);
  return fmt::format("{:.1f} days", s / 86400.0);
}
}  // namespace

namespace {
/// "34256 particles and 80133 structural DOFs", the parts that are there.
std::string sizes_text(const Estimate& e, const char* separator) {
  std::string what = e.particles > 0.0 || e.dofs <= 0.0 ? fmt::format("{:.0f} particles", e.particles) : "";
  if (e.dofs > 0.0) what += fmt::format("{}{:.0f} structural DOFs", what.empty() ? "" : separator, e.dofs);
  return what;
}
}  // namespace

std::string describe(const Estimate& e, int threads) {
  std::string what = sizes_text(e, ", ");
  if (e.steps > 0.0) what += fmt::format(", {:.0f} steps", e.steps);
  std::string time =
      e.steps > 0.0
          ? fmt::format("{} on {} thread{}", duration_text(e.wall_seconds), threads, threads == 1 ? "" : "s")
          : fmt::format("{} per 1,000 steps on {} thread{}", duration_text(1000.0 * e.seconds_per_step),
                        threads, threads == 1 ? "" : "s");
  return fmt::format("{}: about {:.3g} GB and {} (estimated from rates measured on a 2-core machine)", what,
                     e.memory_bytes / 1e9, time);
}

double available_memory_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  double kb = 0.0;
  std::string unit;
  while (meminfo >> key >> kb >> unit) {
    if (key == "MemAvailable:") return kb * 1024.0;
  }
  return std::numeric_limits<double>::infinity();
}

void refuse_beyond_memory(const Estimate& e, bool guard, const std::string& where) {
  const double available = available_memory_bytes();
  if (!guard || e.memory_bytes <= available) return;
  throw Error(
      fmt::format("{}: {} need about {:.3g} GB, more than the {:.3g} GB this machine has free; "
                  "make the case smaller, or give memory_guard: false to run it anyway",
                  where, sizes_text(e, " and "), e.memory_bytes / 1e9, available / 1e9));
}

}  // namespace pdamp::scenario
