// `pdamp analyze` and `pdamp analytic`, end to end through the real binary (PDAMP_BINARY): a monitor.csv of a
// loaded, released and freely decaying tip (synthetic, sampled like the real one) gives back its damping
// ratios and frequency as JSON, starting at the release found in config.resolved.yaml; bad input is refused
// with the file or option and the value, and exit code 2.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "cli_support.hpp"

namespace {

using namespace pdamp::testing_cli;

namespace fs = std::filesystem;

/// The number after "key": in the JSON text; NaN when absent or null.
double number_after(const std::string& json, const std::string& key) {
  const std::size_t at = json.find("\"" + key + "\": ");
  if (at == std::string::npos) return std::nan("");
  const std::string rest = json.substr(at + key.size() + 4);
  if (rest.rfind("null", 0) == 0) return std::nan("");
  return std::stod(rest);
}

constexpr double kPi = std::numbers::pi;
constexpr double kRelease = 6.0e-3;  // s, as in docs/model.md section 5
constexpr double kOffset = 2.0e-6;   // m

/// t,ux,uy,uz every 2.5 us to `duration`: a linear ramp to 0.1 mm until the release, then a viscous decay
/// of frequency `hz` and ratio `zeta` about kOffset in ux (uz decays with ratio 0.1, uy stays 0).
void write_monitor(const fs::path& file, double hz, double zeta, double duration) {
  const double w = 2.0 * kPi * hz, wd = w * std::sqrt(1.0 - zeta * zeta);
  const double w_z = w, wd_z = w * std::sqrt(1.0 - 0.01);
  std::FILE* out = std::fopen(file.c_str(), "w");
  std::fprintf(out, "t,ux,uy,uz\n");
  for (long i = 0; i * 2.5e-6 <= duration; ++i) {
    const double t = i * 2.5e-6, s = t - kRelease;
    const double ux =
        t < kRelease ? 1e-4 * t / kRelease : kOffset + 1e-4 * std::exp(-zeta * w * s) * std::cos(wd * s);
    const double uz =
        t < kRelease ? 1e-6 * t / kRelease : 1e-6 * std::exp(-0.1 * w_z * s) * std::cos(wd_z * s);
    std::fprintf(out, "%.17g,%.17g,0,%.17g\n", t, ux, uz);
  }
  std::fclose(out);
}

class AnalyzeCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pdamp_analyze_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "damper");
    fs::create_directories(dir_ / "empty");
    write_monitor(dir_ / "damper" / "monitor.csv", 600.0, 0.03, 0.025);
    write_monitor(dir_ / "empty" / "monitor.csv", 642.0, 0.002, 0.025);
    for (const char* run : {"damper", "empty"}) {
      std::ofstream(dir_ / run / "config.resolved.yaml")
          << "kind: structure\nloads:\n  - face_set: load\n    pressure: 100000\n"
             "    curve: [[0, 0], [0.005, 1], [0.006, 1], [0.006, 0]]\n";
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string monitor(const char* run = "damper") const { return (dir_ / run / "monitor.csv").string(); }
  fs::path dir_;
};

TEST_F(AnalyzeCli, RecoversDampingAndFrequencyFromTheReleaseOn) {
  const MergedCommand c = run_merged("analyze " + monitor());
  ASSERT_EQ(c.status, 0) << c.output;
  EXPECT_NE(c.output.find("\"start_from\": \"release in config.resolved.yaml\""), std::string::npos)
      << c.output;
  EXPECT_NEAR(number_after(c.output, "start_s"), kRelease, 1e-9);
  for (const char* key : {"zeta_1", "zeta_2", "zeta_bar_5"})
    EXPECT_NEAR(number_after(c.output, key), 0.03, 1e-4) << key;
  const double damped_hz = 600.0 * std::sqrt(1.0 - 0.03 * 0.03);
  EXPECT_NEAR(number_after(c.output, "frequency_hz"), damped_hz, 1e-4 * damped_hz);
  EXPECT_NEAR(number_after(c.output, "equilibrium_m"), kOffset, 1e-8);
  EXPECT_EQ(number_after(c.output, "n_minima"),
            11.0);  // at (k + 1/2) periods of 1.6675 ms after the release, k = 0 ... 10
  EXPECT_NE(c.output.find("\"zeta_of_amplitude\": [\n    {\"t_s\": "), std::string::npos) << c.output;
  EXPECT_NEAR(number_after(c.output, "zeta"), 0.03, 1e-4);  // the first cycle's ratio
}

TEST_F(AnalyzeCli, FrequencyShiftAgainstTheEmptyStructure) {
  const MergedCommand c = run_merged("analyze " + monitor() + " --empty " + monitor("empty"));
  ASSERT_EQ(c.status, 0) << c.output;
  const double damper_hz = 600.0 * std::sqrt(1.0 - 0.03 * 0.03),
               empty_hz = 642.0 * std::sqrt(1.0 - 0.002 * 0.002);
  EXPECT_NEAR(number_after(c.output, "frequency_empty_hz"), empty_hz, 1e-4 * empty_hz);
  EXPECT_NEAR(number_after(c.output, "frequency_shift_hz"), damper_hz - empty_hz, 0.05);
  EXPECT_NEAR(number_after(c.output, "frequency_shift_relative"), damper_hz / empty_hz - 1.0, 1e-4);
}

TEST_F(AnalyzeCli, ComponentAndStartTimeAreOptions) {
  // uz decays with zeta = 0.1; from 8 ms on, the ramp and the first part of the decay are left out.
  const MergedCommand c = run_merged("analyze " + monitor() + " --component uz --from 0.008");
  ASSERT_EQ(c.status, 0) << c.output;
  EXPECT_NE(c.output.find("\"start_from\": \"--from\""), std::string::npos);
  EXPECT_NEAR(number_after(c.output, "start_s"), 0.008, 1e-9);
  EXPECT_NEAR(number_after(c.output, "zeta_1"), 0.1, 1e-4);
  EXPECT_NEAR(number_after(c.output, "zeta_bar_5"), 0.1, 1e-4);
}

TEST_F(AnalyzeCli, BadInputIsRefusedNamingTheThingAndValue) {
  struct Case {
    std::string arguments, message;
  };
  const std::string m = monitor();
  for (const Case& bad : {
           Case{"analyze " + (dir_ / "none.csv").string(), (dir_ / "none.csv").string() + ": cannot open"},
           Case{"analyze " + m + " --component uq", m + ": no column 'uq'; available: t, ux, uy, uz"},
           Case{"analyze " + m + " --from 1",
                "--from: 1 s is not before the last sample of " + m + " (t = 0.025 s)"},
           Case{"analyze " + m + " --from 0.0195",
                m + ": ux: 3 local minima after t = 0.0195 s, zeta_bar_5 needs 6 (run longer, or --partial"},
           Case{"analyze " + m + " --from 0.0225",
                m + ": ux: 1 local minimum after t = 0.0225 s, zeta_1 needs 2: the signal is too short"},
           Case{"analyze " + m + " --component uy",
                m + ": uy: 0 local minima after t = 0.006 s, zeta_1 needs 2"},
       }) {
    const MergedCommand c = run_merged(bad.arguments);
    EXPECT_EQ(c.status, 2) << bad.arguments << "\n" << c.output;
    EXPECT_NE(c.output.find("pdamp: error: " + bad.message), std::string::npos) << bad.arguments << "\n"
                                                                                << c.output;
  }
}

// The noise floor (docs/analysis.md) is an option: a fraction in [0, 1), 0 for none.
TEST_F(AnalyzeCli, NoiseFloorIsAnOptionInItsRange) {
  const MergedCommand bad = run_merged("analyze " + monitor() + " --noise-floor 2");
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("--noise-floor: Value 2 not in range"), std::string::npos) << bad.output;
  const MergedCommand none = run_merged("analyze " + monitor() + " --noise-floor 0");
  ASSERT_EQ(none.status, 0) << none.output;
  EXPECT_NEAR(number_after(none.output, "zeta_1"),
              number_after(run_merged("analyze " + monitor()).output, "zeta_1"), 1e-6)
      << "this clean decay stays above the floor";
}

TEST_F(AnalyzeCli, PartialPrintsNullForWhatNeedsMoreMinima) {
  const MergedCommand c = run_merged("analyze " + monitor() + " --from 0.0195 --partial");
  ASSERT_EQ(c.status, 0) << c.output;
  EXPECT_NEAR(number_after(c.output, "zeta_1"), 0.03, 1e-4);
  EXPECT_NE(c.output.find("\"zeta_bar_5\": null"), std::string::npos) << c.output;
  EXPECT_NE(c.output.find("zeta_bar_5: needs 6 local minima after t = 0.0195 s, found 3"), std::string::npos);
}

TEST(AnalyticCli, PrintsTheModelWorkAndDampingRatio) {
  // Shear: W = 0.11 * 0.4 * 2 * tan(0.001) J; four strokes a cycle; zeta = 4 W / (4 pi U).
  const MergedCommand shear = run_merged(
      "analytic --model shear --mu 0.4 --normal-force 2 --length 0.11 --phi 0.001 --strain-energy 1e-3");
  ASSERT_EQ(shear.status, 0) << shear.output;
  const double work = 0.11 * 0.4 * 2.0 * std::tan(0.001);
  EXPECT_NEAR(number_after(shear.output, "dissipated_work_j"), work, 1e-9 * work);
  EXPECT_NEAR(number_after(shear.output, "dissipated_work_per_cycle_j"), 4.0 * work, 1e-9 * work);
  EXPECT_NEAR(number_after(shear.output, "zeta"), work / (kPi * 1e-3), 1e-9);
  // Bending: W = (b/4) tan(phi) mu F_N,x.
  const MergedCommand bending = run_merged(
      "analytic --model bending --mu 0.4 --normal-force 2 --length 0.11 --width 0.018 --phi 0.001");
  ASSERT_EQ(bending.status, 0) << bending.output;
  EXPECT_NEAR(number_after(bending.output, "dissipated_work_j"), 0.018 / 4.0 * std::tan(0.001) * 0.8, 1e-15);
  EXPECT_TRUE(std::isnan(number_after(bending.output, "zeta")));  // no --strain-energy

  const MergedCommand no_width =
      run_merged("analytic --model bending --mu 0.4 --normal-force 2 --length 0.11 --phi 0.001");
  EXPECT_EQ(no_width.status, 2);
  EXPECT_NE(no_width.output.find("pdamp: error: --width: required by the bending model"), std::string::npos);
  const MergedCommand negative =
      run_merged("analytic --model shear --mu -0.1 --normal-force 2 --length 0.11 --phi 0.001");
  EXPECT_EQ(negative.status, 2);
  EXPECT_NE(negative.output.find("pdamp: error: --mu: -0.1, must be >= 0"), std::string::npos)
      << negative.output;
}

}  // namespace
