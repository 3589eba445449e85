// The estimates `pdamp check` prints and the memory guard uses (docs/reliability.md, "Estimates"): counts and
// volumes known before any particle is generated, checked against generating them and against the
// log-normal's closed-form moment.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "dem/particle_generation.hpp"
#include "scenario/estimate.hpp"

namespace pdamp::scenario {
namespace {

TEST(Estimate, MeanParticleVolumeMatchesTheLogNormalMomentAndTheMonodisperseSphere) {
  // Cut-offs far out: the truncated distribution is the log-normal, E[D^3] = D50^3 exp(9 sigma^2 / 2).
  const double d50 = 1e-3, sigma = 0.2707;
  const dem::SizeDistribution wide{d50, sigma, 0.5 * d50 * std::exp(-8 * sigma),
                                   0.5 * d50 * std::exp(8 * sigma)};
  const double exact = std::numbers::pi / 6.0 * d50 * d50 * d50 * std::exp(4.5 * sigma * sigma);
  EXPECT_NEAR(mean_particle_volume(wide), exact, 1e-5 * exact);
  const dem::SizeDistribution mono{d50, 0.0, 0.0, 0.0};
  EXPECT_DOUBLE_EQ(mean_particle_volume(mono), std::numbers::pi / 6.0 * d50 * d50 * d50);
  // The paper's cut-offs against the mean of many drawn radii.
  const dem::SizeDistribution paper{d50, sigma, 0.353414e-3, 0.707385e-3};
  dem::RadiusSampler draw(paper, 5);
  double sum = 0.0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const double r = draw();
    sum += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  EXPECT_NEAR(mean_particle_volume(paper), sum / n, 3e-3 * sum / n);
}

TEST(Estimate, GridCountIsWhatGenerationMakes) {
  dem::GenerationParams g;
  g.distribution = {1e-3, 0.2707, 0.353414e-3, 0.707385e-3};
  g.region_min = {0, 0, 0};
  g.region_max = {0.006, 0.0045, 0.011};
  EXPECT_EQ(estimated_count(g), dem::generate_particles(g).size());
  g.count = 7;
  EXPECT_EQ(estimated_count(g), dem::generate_particles(g).size());
  g.arrangement = dem::Arrangement::random;
  g.count = 20;
  EXPECT_EQ(estimated_count(g), 20u);
}

TEST(Estimate, MemoryAndTimeFollowTheMeasuredRatesAndTheGuardRefusesBeyondFreeMemory) {
  const Estimate e = estimate_run(34256, 12000, 80133, 2);
  EXPECT_NEAR(e.memory_bytes, kBytesBase + 34256 * kBytesPerParticle + 80133 * kBytesPerDof, 1.0);
  EXPECT_GT(e.wall_seconds, 200.0);  // the default damper: 310 s measured
  EXPECT_LT(e.wall_seconds, 450.0);
  EXPECT_NO_THROW(refuse_beyond_memory(e, true, "here"));
  const Estimate huge = estimate_run(2.3e9, 0, 0, 2);  // the real powder: 3 TB
  try {
    refuse_beyond_memory(huge, true, "packing_density");
    ADD_FAILURE() << "3 TB was not refused";
  } catch (const Error& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("packing_density: 2300000000 particles need about 2.99e+03 GB"), std::string::npos)
        << what;
    EXPECT_NE(what.find("memory_guard: false"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(refuse_beyond_memory(huge, false, "packing_density"));
}

}  // namespace
}  // namespace pdamp::scenario
