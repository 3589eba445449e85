#pragma once
// What a case will cost, known before anything is generated or allocated (docs/reliability.md, "Estimates"):
// the particle count from the case's numbers alone, the memory from the bytes per particle and per degree of
// freedom measured on this machine (docs/performance.md, "Memory"), the wall time from measured rates.
// `pdamp check` prints it for every valid case; a case whose memory exceeds what the machine has free is
// refused before its particles exist, unless its `memory_guard: false` says otherwise.
#include <cstdint>
#include <string>

#include "dem/particle_generation.hpp"

namespace pdamp::scenario {

/// Measured on this machine (2 cores, 24 GiB; docs/performance.md "Memory" and "Scaling").
inline constexpr double kBytesPerParticle = 1300.0;  ///< a dense powder: 780 B + 2.6 contacts x 204 B
inline constexpr double kBytesPerDof = 7100.0;  ///< the structure with its factor (h = 1 mm: 0.57 GB / 80k)
inline constexpr double kBytesBase = 30.0e6;    ///< the process without a case
inline constexpr double kParticleStepsPerSecondPerThread = 6.6e6;  ///< the powder, general kernel
inline constexpr double kDofStepsPerSecondPerThread = 2.7e6;       ///< the structure's step, 80k DOFs
/// A coupled step against its powder and structure parts: the default damper's 25.8 ms (310 s for 12,000
/// steps, 2 threads) against the 17.8 ms the two rates give.
inline constexpr double kCoupledStepFactor = 1.45;

/// Mean volume of a particle of the distribution [m^3] (the truncated log-normal by quadrature).
double mean_particle_volume(const dem::SizeDistribution& distribution);

/// The particles `generate` makes, without making them: the lattice's sites for a grid (or `count`, if
/// smaller), `count` at random.
std::size_t estimated_count(const dem::GenerationParams& params);

struct Estimate {
  double particles = 0.0;
  double steps = 0.0;  ///< 0 when not known before the run (a preparation stops on measured rest)
  double dofs = 0.0;   ///< the structure's free DOFs
  double memory_bytes = 0.0;
  double wall_seconds = 0.0;  ///< 0 when the steps are not known
  double seconds_per_step = 0.0;
};

Estimate estimate_run(double particles, double steps, double dofs, int threads);

/// "34256 particles, 12000 steps, 80133 DOFs: about 0.62 GB and 5.2 min on 2 threads (...)".
std::string describe(const Estimate& estimate, int threads);

/// The memory this machine has free now [bytes] (MemAvailable of /proc/meminfo), or infinity where unknown.
double available_memory_bytes();

/// Refuses (pdamp::Error naming `where` and the override key) a case whose estimate exceeds the free memory,
/// unless `guard` is false.
void refuse_beyond_memory(const Estimate& estimate, bool guard, const std::string& where);

}  // namespace pdamp::scenario
