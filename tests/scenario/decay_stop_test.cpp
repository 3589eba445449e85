// The decay stop of a damper run (analysis.stop_when_decayed, docs/analysis.md "Ending a run once the decay
// has died"): on a synthetic decay that sinks into noise, the rule stops after the analysis has cut at the
// noise floor, and the figures of the stopped history are those of the whole history, bit for bit; a decay
// that is still above the floor at the end, or a disabled rule, never stops.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "analysis/damping.hpp"
#include "scenario/decay_stop.hpp"

namespace pdamp::scenario {
namespace {

constexpr double kDt = 2.5e-6, kRelease = 6.0e-3, kDuration = 0.03, kFrequency = 690.0;

/// A tip history: a ramp to the load's deflection, released at 6 ms into a viscous decay of ratio zeta
/// about a small offset, plus a deterministic noise of `noise` times the amplitude (the powder's jitter).
struct History {
  std::vector<double> t;
  std::vector<Vec3> u;
};
History synthetic_decay(double zeta, double noise) {
  History h;
  const double amplitude = 8e-5, offset = -3e-7;
  const double w = 2.0 * std::numbers::pi * kFrequency, wd = w * std::sqrt(1.0 - zeta * zeta);
  std::uint64_t state = 12345;
  auto uniform = [&state] {  // in [-1, 1)
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / 4503599627370496.0 - 1.0;
  };
  const auto n = static_cast<std::size_t>(std::llround(kDuration / kDt));
  for (std::size_t k = 0; k <= n; ++k) {
    const double t = k * kDt;
    const double s = t - kRelease;
    const double x = s < 0.0 ? amplitude * t / kRelease
                             : offset + (amplitude - offset) * std::exp(-zeta * w * s) * std::cos(wd * s);
    h.t.push_back(t);
    h.u.push_back(Vec3{x + noise * amplitude * uniform(), 0.0, 0.0});
  }
  return h;
}

analysis::DampingResult analysis_of(const History& h, std::size_t n) {
  std::vector<double> x(n);
  for (std::size_t k = 0; k < n; ++k) x[k] = h.u[k].x;
  analysis::DecayOptions options;
  options.start_time = kRelease;
  return analysis::analyse_decay(std::span<const double>(h.t).first(n), x, options);
}

/// The first sample count at which the rule stops, checked once per period as the run loop does; 0: never.
std::size_t stop_sample(const DecayStop& stop, const History& h, std::string* why) {
  const auto interval = static_cast<std::size_t>(std::llround(1.0 / (kFrequency * kDt)));
  for (std::size_t n = interval; n <= h.t.size(); n += interval) {
    if (decay_has_died(stop, std::span<const double>(h.t).first(n), std::span<const Vec3>(h.u).first(n),
                       interval, why))
      return n;
  }
  return 0;
}

DecayStop enabled_stop() {
  DecayStop stop;
  stop.enabled = true;
  stop.from = kRelease;
  return stop;
}

TEST(DecayStop, StopsAfterTheNoiseFloorWithTheWholeHistorysFigures) {
  const History h = synthetic_decay(0.12, 2e-5);
  const analysis::DampingResult whole = analysis_of(h, h.t.size());
  ASSERT_FALSE(std::isnan(whole.cut_time)) << "the whole history must reach the noise floor";
  std::string why;
  const std::size_t n = stop_sample(enabled_stop(), h, &why);
  ASSERT_GT(n, 0U);
  const double t_stop = h.t[n - 1];
  // Not before the cut and its two periods of margin; well before the end (the decay is 0.003 of its start
  // about 11 ms after the release).
  EXPECT_GE(t_stop, whole.cut_time + 2.0 / whole.frequency_hz);
  EXPECT_LT(t_stop, 0.025);
  EXPECT_NE(why.find("the decay died"), std::string::npos) << why;
  const analysis::DampingResult stopped = analysis_of(h, n);
  EXPECT_EQ(stopped.zeta_1, whole.zeta_1);
  EXPECT_EQ(stopped.zeta_2, whole.zeta_2);
  EXPECT_EQ(stopped.zeta_bar_5, whole.zeta_bar_5);
  EXPECT_EQ(stopped.frequency_hz, whole.frequency_hz);
  EXPECT_EQ(stopped.equilibrium, whole.equilibrium);
  EXPECT_EQ(stopped.cut_time, whole.cut_time);
  EXPECT_NEAR(whole.zeta_bar_5, 0.12, 2e-3);
}

TEST(DecayStop, ADecayStillAboveTheFloorOrADisabledRuleNeverStops) {
  // zeta 0.005: 0.58 of the amplitude is left at 30 ms, far above the floor.
  const History light = synthetic_decay(0.005, 2e-5);
  EXPECT_TRUE(std::isnan(analysis_of(light, light.t.size()).cut_time));
  EXPECT_EQ(stop_sample(enabled_stop(), light, nullptr), 0U);
  const History heavy = synthetic_decay(0.12, 2e-5);
  DecayStop off = enabled_stop();
  off.enabled = false;
  EXPECT_EQ(stop_sample(off, heavy, nullptr), 0U);
}

TEST(Analysis, TheSmoothingsPeriodComesFromTheOpeningExtremaAlone) {
  // The same decay, with a longer noisy tail: the figures do not depend on how long the tail is.
  const History h = synthetic_decay(0.12, 2e-5);
  const analysis::DampingResult at_20ms = analysis_of(h, static_cast<std::size_t>(0.020 / kDt));
  const analysis::DampingResult at_30ms = analysis_of(h, h.t.size());
  EXPECT_EQ(at_20ms.period_extrema, 13U);
  EXPECT_EQ(at_20ms.smoothing_samples, at_30ms.smoothing_samples);
  EXPECT_EQ(at_20ms.zeta_1, at_30ms.zeta_1);
  EXPECT_EQ(at_20ms.zeta_bar_5, at_30ms.zeta_bar_5);
  EXPECT_EQ(at_20ms.frequency_hz, at_30ms.frequency_hz);
}

}  // namespace
}  // namespace pdamp::scenario
