// Decay analysis (docs/model.md section 6) on synthetic signals sampled like the real monitor (dt = 2.5 us):
// the damping ratio and frequency of a viscous decay about an offset equilibrium, per-cycle damping of a
// decay whose rate changes with amplitude, robustness to noise and coarse sampling, and refusals of short
// signals.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "analysis/damping.hpp"
#include "core/error.hpp"

namespace pdamp::analysis {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDt = 2.5e-6;          // s, the monitor's sampling
constexpr double kNaturalHz = 642.354;  // Hz, the paper's empty beam (docs/fem.md)
constexpr double kAmplitude = 1.0e-4;   // m
constexpr double kOffset = 3.7e-5;      // m, equilibrium away from zero

struct Series {
  std::vector<double> t, x;
};

/// x(t) = x_eq + A exp(-zeta w t) cos(w_d t + phase), w_d = w sqrt(1 - zeta^2), for t in [0, duration].
Series viscous_decay(double zeta, double phase, double duration, double dt = kDt) {
  const double w = 2.0 * kPi * kNaturalHz, wd = w * std::sqrt(1.0 - zeta * zeta);
  Series s;
  for (long i = 0; i * dt <= duration; ++i) {
    const double t = i * dt;
    s.t.push_back(t);
    s.x.push_back(kOffset + kAmplitude * std::exp(-zeta * w * t) * std::cos(wd * t + phase));
  }
  return s;
}

/// The series with white noise of standard deviation `sigma` [m] added, from a seeded generator.
Series with_noise(Series s, double sigma, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  for (double& x : s.x) x += noise(random);
  return s;
}

double damped_hz(double zeta) {
  return kNaturalHz * std::sqrt(1.0 - zeta * zeta);
}

std::string scientific(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  return text;
}

TEST(DampingRatio, FromDecrementMatchesClosedForm) {
  EXPECT_EQ(damping_ratio_from_decrement(0.0), 0.0);
  // delta = 2 pi / sqrt(3) gives (2 pi / delta)^2 = 3, zeta = 1/2.
  EXPECT_NEAR(damping_ratio_from_decrement(2.0 * kPi / std::sqrt(3.0)), 0.5, 1e-15);
  // Viscous decay: delta = 2 pi zeta / sqrt(1 - zeta^2) is inverted exactly.
  for (double zeta : {0.001, 0.05, 0.3, 0.9}) {
    EXPECT_NEAR(damping_ratio_from_decrement(2.0 * kPi * zeta / std::sqrt(1.0 - zeta * zeta)), zeta, 1e-14);
  }
  EXPECT_NEAR(log_decrement(1.0, std::exp(-1.0), 5), 0.2, 1e-15);
  EXPECT_LT(damping_ratio_from_decrement(-0.1), 0.0);  // a growing oscillation
}

// zeta in [0.01, 0.3] with a random phase and an offset equilibrium: zeta_1, zeta_2 and zeta_bar_5 within
// 1e-4 (the task asks 1e-3), the frequency within 1e-5 (asked 0.1 %), x_eq within 1 % of the smallest
// amplitude used.
TEST(DecayAnalysis, RecoversViscousDampingRatioFrequencyAndEquilibrium) {
  std::mt19937 random(20261215);
  std::uniform_real_distribution<double> phase(-kPi, kPi);
  double worst_zeta = 0.0, worst_frequency = 0.0;
  for (double zeta : {0.01, 0.02, 0.05, 0.1, 0.2, 0.3}) {
    for (int draw = 0; draw < 4; ++draw) {
      const double p = phase(random);
      const Series s = viscous_decay(zeta, p, 8.0 / kNaturalHz);
      // An exact signal, with no noise: every extremum counts, however small (at zeta 0.3 the last are
      // 1e-6 of the first).
      DecayOptions exact;
      exact.amplitude_floor_fraction = 0.0;
      const DampingResult r = analyse_decay(s.t, s.x, exact);
      SCOPED_TRACE(testing::Message() << "zeta " << zeta << ", phase " << p);
      ASSERT_GE(r.n_minima, 6u);
      EXPECT_TRUE(r.notes.empty());
      for (double measured : {r.zeta_1, r.zeta_2, r.zeta_bar_5}) {
        EXPECT_NEAR(measured, zeta, 1e-4);
        worst_zeta = std::max(worst_zeta, std::abs(measured - zeta));
      }
      EXPECT_NEAR(r.frequency_hz, damped_hz(zeta), 1e-5 * damped_hz(zeta));
      EXPECT_NEAR(r.frequency_from_minima_hz, damped_hz(zeta), 1e-4 * damped_hz(zeta));
      worst_frequency = std::max(worst_frequency, std::abs(r.frequency_hz / damped_hz(zeta) - 1.0));
      EXPECT_NEAR(r.equilibrium, kOffset, 1e-2 * r.minima_amplitudes[5]);
      // Every cycle of a viscous decay has the same ratio.
      for (const CycleDamping& c : r.zeta_of_amplitude) EXPECT_NEAR(c.zeta, zeta, 1e-4);
    }
  }
  RecordProperty("worst_zeta_error", scientific(worst_zeta));
  RecordProperty("worst_relative_frequency_error", scientific(worst_frequency));
}

// A damped decay whose equilibrium then drifts (a powder settling shifts the static sag): its late,
// tiny extrema lie on one side of any level. The analysis stops where one level no longer separates minima
// and maxima, says so, and measures the decay before it.
TEST(DecayAnalysis, StopsWhereTheEquilibriumDriftsAndSaysSo) {
  const double zeta = 0.1;
  Series s = viscous_decay(zeta, 0.3, 14.0 / kNaturalHz);
  const double drift_start = 9.0 / kNaturalHz;
  // The equilibrium sinks by 1 % of the first amplitude over one period, then stays: the oscillation goes on
  // about the new level, several times its own size below the old one.
  for (std::size_t i = 0; i < s.t.size(); ++i)
    if (s.t[i] > drift_start)
      s.x[i] -= 1e-2 * kAmplitude * std::min(1.0, (s.t[i] - drift_start) * kNaturalHz);
  const DampingResult r = analyse_decay(s.t, s.x);
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("analysis stops at t = "), std::string::npos) << r.notes[0];
  EXPECT_GE(r.n_minima, 6u);
  for (double measured : {r.zeta_1, r.zeta_2, r.zeta_bar_5}) EXPECT_NEAR(measured, zeta, 1e-3);
  EXPECT_LT(r.extrema.back().t, 13.0 / kNaturalHz);
}

// The analysis starts at the release: the loading ramp before it (with its own small wiggles) is ignored.
TEST(DecayAnalysis, StartTimeSkipsTheLoadingBeforeRelease) {
  const double zeta = 0.04, release = 6.0e-3;
  const Series free = viscous_decay(zeta, 0.0, 8.0 / kNaturalHz);
  Series s;
  for (long i = 0; i * kDt < release; ++i) {
    const double t = i * kDt;
    s.t.push_back(t);
    s.x.push_back(kOffset + kAmplitude * (t / release + 0.02 * std::sin(2.0 * kPi * kNaturalHz * t)));
  }
  for (std::size_t i = 0; i < free.t.size(); ++i) {
    s.t.push_back(release + free.t[i]);
    s.x.push_back(free.x[i]);
  }
  DecayOptions options;
  options.start_time = release;
  const DampingResult r = analyse_decay(s.t, s.x, options);
  EXPECT_NEAR(r.start_time, release, 0.5 * kDt);
  EXPECT_GE(r.extrema.front().t, release);
  EXPECT_NEAR(r.zeta_1, zeta, 1e-4);
  EXPECT_NEAR(r.zeta_bar_5, zeta, 1e-4);
  EXPECT_NEAR(r.frequency_hz, damped_hz(zeta), 1e-5 * damped_hz(zeta));
}

// 16 samples per period: the parabola through 3 samples still places the extrema well enough for 1e-3.
TEST(DecayAnalysis, ParabolaRefinementHandlesCoarseSampling) {
  const double zeta = 0.05;
  for (double p : {0.0, 0.7, 2.1}) {
    const Series s = viscous_decay(zeta, p, 8.0 / kNaturalHz, 1.0 / (16.0 * kNaturalHz));
    const DampingResult r = analyse_decay(s.t, s.x);
    EXPECT_NEAR(r.zeta_1, zeta, 1e-3) << p;
    EXPECT_NEAR(r.zeta_bar_5, zeta, 1e-3) << p;
    EXPECT_NEAR(r.frequency_hz, damped_hz(zeta), 1e-3 * damped_hz(zeta)) << p;
  }
}

// White noise of 0.1 % of the initial amplitude: no spurious extrema, and a wider parabola window keeps the
// damping ratios within 1e-3.
TEST(DecayAnalysis, NoiseLevelWigglesAreNotExtrema) {
  const double zeta = 0.02;
  const Series s = with_noise(viscous_decay(zeta, 0.3, 8.0 / kNaturalHz), 1e-3 * kAmplitude, 7);
  DecayOptions options;
  options.vertex_half_window = 25;  // +-25 samples: +-4 % of a period
  const DampingResult r = analyse_decay(s.t, s.x, options);
  EXPECT_EQ(r.n_minima, 8u);  // at 0.45, 1.45, ..., 7.45 periods
  EXPECT_EQ(r.n_maxima, 7u);  // at 0.95, ..., 6.95 periods
  EXPECT_NEAR(r.zeta_1, zeta, 1e-3);
  EXPECT_NEAR(r.zeta_2, zeta, 1e-3);
  EXPECT_NEAR(r.zeta_bar_5, zeta, 2e-4);
  EXPECT_NEAR(r.frequency_hz, damped_hz(zeta), 1e-3 * damped_hz(zeta));
}

// Both cuts at once (issue 29, item 10): a decay into noise whose equilibrium then jumps (a settling powder
// changes the static sag), so that from some time on no level lies between the minima and the maxima, while
// the noise floor cuts earlier. The floor's cut applies, and one note says so and names the other rule's
// time; the figures are the decay's.
TEST(DecayAnalysis, OneNoteSaysWhereTheAnalysisStopsWhenBothRulesCut) {
  const double zeta = 0.15, period = 1.0 / kNaturalHz;
  Series s = with_noise(viscous_decay(zeta, 0.3, 14.0 * period), 1e-5 * kAmplitude, 11);
  for (std::size_t i = 0; i < s.t.size(); ++i)
    if (s.t[i] > 9.0 * period)  // the static sag moves, and the beam rings on about it at noise level
      s.x[i] += kAmplitude * (2e-3 + 5e-5 * std::sin(2.0 * std::numbers::pi * kNaturalHz * s.t[i]));
  const DampingResult r = analyse_decay(s.t, s.x);
  std::vector<std::string> stops;
  for (const std::string& note : r.notes)
    if (note.starts_with("analysis stops at")) stops.push_back(note);
  ASSERT_EQ(stops.size(), 1u) << fmt::format("{}", fmt::join(r.notes, "\n"));
  EXPECT_NE(stops[0].find("lie below the noise floor"), std::string::npos) << stops[0];
  EXPECT_NE(stops[0].find("no level lies between all minima and maxima either"), std::string::npos)
      << stops[0];
  EXPECT_NEAR(r.zeta_bar_5, zeta, 1e-3);
  EXPECT_LT(r.cut_time, 9.0 * period) << "the floor cuts before the jump";
}

// A decay that sinks into noise (white noise of 1e-5 of the first amplitude, as a damper's tip carries the
// powder's jitter): the per-cycle table and the frequency stop at the noise floor, 3e-3 of the first
// amplitude, and a note says where; above it every cycle has the decay's ratio. Without the floor the last
// cycles, at noise-level amplitudes, scatter far from it (so the test can fail).
TEST(DecayAnalysis, StopsAtTheNoiseFloorAndSaysSo) {
  const double zeta = 0.15;
  const Series s = with_noise(viscous_decay(zeta, 0.3, 12.0 / kNaturalHz), 1e-5 * kAmplitude, 11);
  auto worst_cycle = [zeta](const DampingResult& r) {
    double worst = 0.0;
    for (const CycleDamping& c : r.zeta_of_amplitude) worst = std::max(worst, std::abs(c.zeta - zeta));
    return worst;
  };
  const DampingResult r = analyse_decay(s.t, s.x);
  const auto floor_note = std::find_if(r.notes.begin(), r.notes.end(), [](const std::string& note) {
    return note.find("lie below the noise floor") != std::string::npos;
  });
  ASSERT_NE(floor_note, r.notes.end());
  EXPECT_NE(floor_note->find("noise floor, 0.003 of the first"), std::string::npos) << *floor_note;
  // One note says where the analysis stops, the cut that applies (issue 29, item 10: there were two, the
  // level's at a later time and the floor's, and a reader could not tell which held for the figures).
  EXPECT_EQ(std::count_if(r.notes.begin(), r.notes.end(),
                          [](const std::string& note) { return note.starts_with("analysis stops at"); }),
            1)
      << fmt::format("{}", fmt::join(r.notes, "\n"));
  const double first = std::abs(r.extrema.front().x - r.equilibrium);
  for (const CycleDamping& c : r.zeta_of_amplitude) EXPECT_GE(c.amplitude, 3e-3 * first);
  EXPECT_EQ(r.zeta_of_amplitude.size(), r.extrema.size() - 2);
  EXPECT_LT(std::abs(r.extrema.back().x - r.equilibrium), 0.02 * first) << "the decay's own extrema are kept";
  EXPECT_LT(worst_cycle(r), 0.01);
  EXPECT_NEAR(r.frequency_hz, damped_hz(zeta), 1e-3 * damped_hz(zeta));
  EXPECT_NEAR(r.zeta_bar_5, zeta, 1e-3);
  DecayOptions no_floor;
  no_floor.amplitude_floor_fraction = 0.0;
  const DampingResult all = analyse_decay(s.t, s.x, no_floor);
  EXPECT_GT(all.zeta_of_amplitude.size(), r.zeta_of_amplitude.size());
  // Without the floor the cycles in the noise are off by 0.011 here, against 6e-5 with it. (0.44 while the
  // smoothing's period came from every raw extremum: the noise's extrema shortened it, and the smoothing let
  // more noise through; it now comes from the opening extrema, docs/analysis.md step 2.)
  EXPECT_GT(worst_cycle(all), 0.005);
  std::printf("noise floor: %zu of %zu extrema kept; worst per-cycle error %.2g (without the floor %.2g)\n",
              r.extrema.size(), all.extrema.size(), worst_cycle(r), worst_cycle(all));
}

// The free decay of the FEM beam carries its second bending mode (6.27 times the fundamental) at 2 % of the
// amplitude, which moves the extrema by 2 % and the per-cycle ratios by +-0.005. The default smoothing must
// remove it; without smoothing the error is that large (so the test can fail).
TEST(DecayAnalysis, SmoothingRemovesTheSecondBendingMode) {
  const double zeta = 0.02, w = 2.0 * kPi * kNaturalHz, w2 = 6.27 * w;
  Series s = viscous_decay(zeta, 0.0, 8.0 / kNaturalHz);
  for (std::size_t i = 0; i < s.t.size(); ++i)
    s.x[i] += 0.02 * kAmplitude * std::exp(-0.005 * w2 * s.t[i]) * std::cos(w2 * s.t[i] + 0.4);
  const DampingResult smoothed = analyse_decay(s.t, s.x);
  EXPECT_GT(smoothed.smoothing_samples, 50u);  // about a sixth of the 623 samples per period
  double worst_smoothed = 0.0;
  for (const CycleDamping& c : smoothed.zeta_of_amplitude)
    worst_smoothed = std::max(worst_smoothed, std::abs(c.zeta - zeta));
  EXPECT_LT(worst_smoothed, 1e-4);
  EXPECT_NEAR(smoothed.zeta_1, zeta, 1e-4);
  EXPECT_NEAR(smoothed.zeta_bar_5, zeta, 1e-4);
  EXPECT_NEAR(smoothed.frequency_hz, damped_hz(zeta), 1e-4 * damped_hz(zeta));
  // The gain of the smoothing is divided out: amplitudes are those of the fundamental.
  EXPECT_NEAR(smoothed.minima_amplitudes[0], kAmplitude * std::exp(-zeta * w * smoothed.extrema[0].t),
              2e-3 * kAmplitude);

  DecayOptions raw;
  raw.smoothing_fraction = 0.0;
  const DampingResult unsmoothed = analyse_decay(s.t, s.x, raw);
  EXPECT_EQ(unsmoothed.smoothing_samples, 1u);
  double worst_raw = 0.0;
  for (const CycleDamping& c : unsmoothed.zeta_of_amplitude)
    worst_raw = std::max(worst_raw, std::abs(c.zeta - zeta));
  EXPECT_GT(worst_raw, 1e-3);
  RecordProperty("worst_cycle_zeta_error_smoothed", scientific(worst_smoothed));
  RecordProperty("worst_cycle_zeta_error_unsmoothed", scientific(worst_raw));
}

// A Coulomb-like decay, linear in time: A(t) = A0 (1 - c t). Each cycle's ratio is then
// zeta(ln(A(t1)/A(t2))) and grows as the amplitude falls; the per-cycle values must follow it.
TEST(DecayAnalysis, PerCycleDampingOfLinearDecayRisesAsAmplitudeFalls) {
  const double period = 1.0 / kNaturalHz, duration = 12.0 * period;
  const double rate = 0.75 / duration;  // A falls to 25 % at the end
  auto envelope = [&](double t) { return kAmplitude * (1.0 - rate * t); };
  Series s;
  for (long i = 0; i * kDt <= duration; ++i) {
    const double t = i * kDt;
    s.t.push_back(t);
    s.x.push_back(kOffset + envelope(t) * std::cos(2.0 * kPi * kNaturalHz * t + 1.1));
  }
  const DampingResult r = analyse_decay(s.t, s.x);
  EXPECT_NEAR(r.equilibrium, kOffset, 1e-3 * kAmplitude);
  ASSERT_GE(r.zeta_of_amplitude.size(), 20u);
  double previous_minima = 0.0, previous_maxima = 0.0, worst = 0.0;
  for (const CycleDamping& c : r.zeta_of_amplitude) {
    const double a1 = envelope(c.t - 0.5 * period), a2 = envelope(c.t + 0.5 * period);
    const double expected = damping_ratio_from_decrement(std::log(a1 / a2));
    EXPECT_NEAR(c.zeta, expected, 1e-3) << "cycle at t = " << c.t;
    EXPECT_NEAR(c.amplitude, std::sqrt(a1 * a2), 2e-3 * kAmplitude) << "cycle at t = " << c.t;
    worst = std::max(worst, std::abs(c.zeta - expected));
    double& previous = c.from_minima ? previous_minima : previous_maxima;
    EXPECT_GT(c.zeta, previous) << "zeta must rise as the amplitude falls, t = " << c.t;
    previous = c.zeta;
  }
  // From about 0.01 in the first cycle to about 0.03 at a quarter of the amplitude.
  EXPECT_GT(r.zeta_of_amplitude.back().zeta, 2.5 * r.zeta_of_amplitude.front().zeta);
  EXPECT_NEAR(r.frequency_hz, kNaturalHz, 1e-4 * kNaturalHz);
  RecordProperty("worst_cycle_zeta_error", scientific(worst));
}

TEST(DecayAnalysis, GivenEquilibriumIsUsedAsIs) {
  const Series s = viscous_decay(0.05, 0.4, 8.0 / kNaturalHz);
  DecayOptions options;
  options.equilibrium_method = EquilibriumMethod::kGiven;
  options.equilibrium = kOffset;
  const DampingResult r = analyse_decay(s.t, s.x, options);
  EXPECT_EQ(r.equilibrium, kOffset);
  EXPECT_NEAR(r.zeta_bar_5, 0.05, 1e-4);
  // A wrong equilibrium biases the ratio: 10 % of the 6th amplitude too high makes the minima's amplitudes
  // decay less.
  options.equilibrium = kOffset + 0.1 * r.minima_amplitudes[5];
  EXPECT_LT(analyse_decay(s.t, s.x, options).zeta_bar_5, 0.05 - 1e-3);
}

TEST(DecayAnalysis, FewerThanSixMinimaGiveNanWithReason) {
  // Minima at 0.5, 1.5, 2.5, 3.5 periods; the smoothing loses the last sixth of a period.
  const Series s = viscous_decay(0.05, 0.0, 3.9 / kNaturalHz);
  const DampingResult r = analyse_decay(s.t, s.x);
  EXPECT_EQ(r.n_minima, 4u);
  EXPECT_NEAR(r.zeta_1, 0.05, 1e-4);
  EXPECT_NEAR(r.zeta_2, 0.05, 1e-4);
  EXPECT_TRUE(std::isnan(r.zeta_bar_5));
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_EQ(r.notes[0], "zeta_bar_5: needs 6 local minima after t = 0 s, found 4");
}

TEST(DecayAnalysis, TooShortSignalIsRefusedWithTheCount) {
  const Series s = viscous_decay(0.05, 0.0, 1.2 / kNaturalHz);  // one minimum at half a period
  try {
    analyse_decay(s.t, s.x);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(
        e.what(),
        "1 local minimum after t = 0 s, zeta_1 needs 2: the signal is too short or does not oscillate");
  }
  const std::vector<double> t = {0.0, 1.0, 2.0, 3.0}, flat = {1.0, 1.0, 1.0, 1.0};
  EXPECT_THROW(analyse_decay(t, flat), Error);
}

TEST(DecayAnalysis, UnusableSeriesAreRefused) {
  const Series s = viscous_decay(0.05, 0.0, 8.0 / kNaturalHz);
  DecayOptions late;
  late.start_time = 1.0;
  try {
    analyse_decay(s.t, s.x, late);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("start time 1 s is not before the last sample"), std::string::npos)
        << e.what();
  }
  std::vector<double> t = s.t;
  t[10] = t[9];
  EXPECT_THROW(analyse_decay(t, s.x), Error);
  EXPECT_THROW(analyse_decay(std::span(s.t).first(100), s.x), Error);
  std::vector<double> x = s.x;
  x[5] = std::nan("");
  EXPECT_THROW(analyse_decay(s.t, x), Error);
}

TEST(DecayAnalysis, ExtremaAlternateAndAreRefinedBetweenSamples) {
  const Series s = viscous_decay(0.0, 0.0, 3.0 / kNaturalHz);  // undamped: minima at (k + 1/2) T
  const std::vector<Extremum> extrema = find_extrema(s.t, s.x, {});
  ASSERT_EQ(extrema.size(), 5u);  // the maximum at t = 0 is on the first sample and not reported
  for (std::size_t k = 0; k < extrema.size(); ++k) {
    EXPECT_EQ(extrema[k].is_minimum, k % 2 == 0);
    EXPECT_NEAR(extrema[k].t, 0.5 * (k + 1) / kNaturalHz, 1e-3 * kDt);
    EXPECT_NEAR(extrema[k].x, kOffset + (k % 2 == 0 ? -kAmplitude : kAmplitude), 1e-8 * kAmplitude);
  }
}

TEST(FrequencyShift, RelativeAndAbsoluteAgainstEmptyStructure) {
  const FrequencyShift shift = frequency_shift(600.0, 642.0);
  EXPECT_DOUBLE_EQ(shift.shift_hz, -42.0);
  EXPECT_DOUBLE_EQ(shift.relative, -42.0 / 642.0);
  EXPECT_THROW(frequency_shift(600.0, 0.0), Error);
}

}  // namespace
}  // namespace pdamp::analysis
