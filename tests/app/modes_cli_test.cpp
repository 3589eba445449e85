// `pdamp modes` of a damper case (the empty structure, and with --with-powder-mass the powder carried as a
// rigid mass on the cavity walls), and the time-step check against the structure's lowest mode that every
// structure and damper run makes (docs/fem.md, "Unresolved modes"; issue 13, items 8 and 10).
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace {

using namespace pdamp::testing_cli;

const std::string kBeam = R"(kind: structure
time: {dt: DT, duration: 0.01, rho_inf: 0.8}
mesh:
  box: {size: [0.004, 0.004, 0.040], element_size: 0.002}
material: {density: 8000, youngs_modulus: 175.0e9, poisson: 0.27}
clamp: [{node_set: clamp}]
loads:
  - {face_set: load, pressure: 1.0e5, curve: [[0, 0], [4.0e-3, 1], [5.0e-3, 1], [5.0e-3, 0]]}
monitor: monitor
)";

/// The frequencies `pdamp modes` prints, and its header line.
std::vector<double> frequencies(const std::string& out, std::string* header = nullptr) {
  std::istringstream in(out);
  std::string line;
  std::vector<double> f;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0) {
      if (header) *header = line;
      continue;
    }
    const auto comma = line.find(',');
    if (comma != std::string::npos && line.rfind("mode", 0) != 0)
      f.push_back(std::stod(line.substr(comma + 1)));
  }
  return f;
}

double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\": ");
  return at == std::string::npos ? NAN : std::stod(json.substr(at + key.size() + 4));
}

/// A mass as `pdamp modes` prints it (6 significant digits).
std::string fmt_mass(double kg) {
  char text[64];
  std::snprintf(text, sizeof text, "%.6g kg", kg);
  return text;
}

/// The dt the warning proposes, as it prints it (4 significant digits).
std::string fmt_dt(double s) {
  char text[64];
  std::snprintf(text, sizeof text, "take dt <= %.4g s", s);
  return text;
}

class ModesCli : public ScratchTest {};

// kSmallDamper (256 particles of 1 mm, 8000 kg/m^3, on a grid in a 6 x 6 x 20 mm steel beam): the empty
// structure's first mode is the one the run records; the powder's mass (1.07 g on a 3.71 g beam)
// lowers it, but by less than the same mass spread evenly over the whole length would (the cavity stops 2 mm
// short of the clamp and of the tip).
TEST_F(ModesCli, DamperCaseGivesTheEmptyStructuresModesAndThePowderAsAddedMass) {
  write("damper.yaml", kSmallDamper);
  const CommandResult empty = pdamp("modes damper.yaml --count 2");
  ASSERT_EQ(empty.exit_code, 0) << empty.err;
  std::string header;
  const std::vector<double> f0 = frequencies(empty.out, &header);
  ASSERT_EQ(f0.size(), 2u) << empty.out;
  EXPECT_NE(header.find("empty structure"), std::string::npos) << header;
  EXPECT_NEAR(f0[0], f0[1], 1e-6 * f0[0]) << "the square section bends alike in x and y";

  const CommandResult loaded = pdamp("modes damper.yaml --count 2 --with-powder-mass");
  ASSERT_EQ(loaded.exit_code, 0) << loaded.err;
  const std::vector<double> f1 = frequencies(loaded.out, &header);
  ASSERT_EQ(f1.size(), 2u) << loaded.out;
  const double powder = 256 * 4.0 / 3.0 * std::numbers::pi * 0.0005 * 0.0005 * 0.0005 * 8000.0;
  EXPECT_NE(header.find(fmt_mass(powder)), std::string::npos) << header << " vs " << fmt_mass(powder);
  const double structure = 8000.0 * (6.0 * 6.0 * 20.0 - 4.0 * 4.0 * 16.0) * 1e-9;
  const double spread_evenly = std::sqrt(structure / (structure + powder));
  EXPECT_LT(f1[0], 0.99 * f0[0]);
  EXPECT_GT(f1[0], spread_evenly * f0[0]) << f1[0] / f0[0] << " vs " << spread_evenly;

  // The run records the same first mode, with its steps per period.
  ASSERT_EQ(pdamp("run damper.yaml --out out --quiet --no-plot --threads 1").exit_code, 0);
  const std::string summary = read_file(dir_ / "out/summary.json");
  EXPECT_NEAR(json_number(summary, "first_mode_hz"), f0[0], 1e-6 * f0[0]) << summary;
  EXPECT_NEAR(json_number(summary, "steps_per_first_mode"), 1.0 / (f0[0] * 2.5e-6), 1e-3) << summary;
  EXPECT_NE(summary.find("\"warnings\": []"), std::string::npos) << summary;

  write("beam.yaml", std::string(kBeam).replace(kBeam.find("DT"), 2, "2.5e-6"));
  EXPECT_NE(pdamp("modes beam.yaml --with-powder-mass").err.find("a structure case has no powder"),
            std::string::npos);
}

// dt 2e-4 s gives the 4 x 4 x 40 mm beam's first mode (2.0 kHz at h = 2 mm) 2.5 steps per period: the run
// warns, naming the dt that resolves it; at 2e-5 s (25 steps) it does not.
TEST_F(ModesCli, ARunWarnsWhenDtResolvesTheFirstModeWithFewerThanTwentySteps) {
  write("coarse.yaml", std::string(kBeam).replace(kBeam.find("DT"), 2, "2.0e-4"));
  const CommandResult coarse = pdamp("run coarse.yaml --out coarse --quiet --no-plot");
  ASSERT_EQ(coarse.exit_code, 0) << coarse.err;
  EXPECT_NE(coarse.err.find("pdamp run: warning: time.dt 0.0002 s resolves the structure's lowest mode"),
            std::string::npos)
      << coarse.err;
  EXPECT_NE(coarse.err.find("fewer than 20"), std::string::npos) << coarse.err;
  const std::string summary = read_file(dir_ / "coarse/summary.json");
  const double f = json_number(summary, "first_mode_hz");
  EXPECT_GT(f, 1900.0);
  EXPECT_LT(f, 2100.0);
  EXPECT_NEAR(json_number(summary, "steps_per_first_mode"), 1.0 / (f * 2.0e-4), 1e-9) << summary;
  EXPECT_NE(summary.find(fmt_dt(1.0 / (20.0 * f))), std::string::npos) << summary << fmt_dt(1.0 / (20.0 * f));

  write("fine.yaml", std::string(kBeam).replace(kBeam.find("DT"), 2, "2.0e-5"));
  const CommandResult fine = pdamp("run fine.yaml --out fine --quiet --no-plot");
  ASSERT_EQ(fine.exit_code, 0) << fine.err;
  EXPECT_EQ(fine.err.find("warning"), std::string::npos) << fine.err;
  EXPECT_NEAR(json_number(read_file(dir_ / "fine/summary.json"), "steps_per_first_mode"), 1.0 / (f * 2.0e-5),
              1e-6);
}

}  // namespace

namespace {

using namespace pdamp::testing_cli;

// `check` and `prepare --check` print the estimate; a case that cannot fit is refused at once, naming the key
// (issue 13, item 4): the paper's cavity with a D50 = 50 um powder (2.7e8 particles, 357 GB), a random count
// of 2e9 in a 12 mm box.
TEST(Estimates, CheckPrintsThemAndHugeCasesAreRefusedBeforeAnythingIsGenerated) {
  const fs::path dir = fs::temp_directory_path() / "pdamp_estimates_cli";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string examples = std::string(PDAMP_SOURCE_DIR) + "/examples/";
  const MergedCommand demo = run_merged("check " + examples + "demo_dem.yaml");
  EXPECT_EQ(demo.status, 0) << demo.output;
  EXPECT_NE(demo.output.find("estimate: 1000 particles, 60000 steps: about"), std::string::npos)
      << demo.output;
  const MergedCommand packing = run_merged("prepare " + examples + "packing_default.yaml --check");
  EXPECT_EQ(packing.status, 0) << packing.output;
  EXPECT_NE(packing.output.find("estimate: 35817 particles: about 0.0766 GB"), std::string::npos)
      << packing.output;

  std::ifstream in(examples + "packing_default.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text += "powder: {distribution: {d50: 5.0e-5, sigma: 0.2707, r_min: 1.76707e-5, r_max: 3.536925e-5}}\n";
  std::ofstream(dir / "fine.yaml") << text;
  const MergedCommand fine = run_merged("prepare " + (dir / "fine.yaml").string() + " --check");
  EXPECT_EQ(fine.status, 2) << fine.output;
  EXPECT_NE(fine.output.find("packing_density: 2748754"), std::string::npos) << fine.output;
  EXPECT_NE(fine.output.find("particles need about 357 GB"), std::string::npos) << fine.output;
  EXPECT_NE(fine.output.find("give memory_guard: false"), std::string::npos) << fine.output;
  std::ofstream(dir / "fine.yaml", std::ios::app) << "memory_guard: false\n";
  const MergedCommand forced = run_merged("prepare " + (dir / "fine.yaml").string() + " --check");
  EXPECT_EQ(forced.status, 0) << forced.output;
  EXPECT_NE(forced.output.find("particles: about 357 GB"), std::string::npos) << forced.output;

  std::ifstream dem_in(examples + "demo_dem.yaml");
  std::string dem((std::istreambuf_iterator<char>(dem_in)), std::istreambuf_iterator<char>());
  dem.replace(dem.find("count: 1000"), 11, "count: 2000000000");
  std::ofstream(dir / "many.yaml") << dem;
  const MergedCommand many = run_merged("check " + (dir / "many.yaml").string());
  EXPECT_EQ(many.status, 2) << many.output;
  EXPECT_NE(many.output.find("particles.generate.count: 2000000000: those particles would fill"),
            std::string::npos)
      << many.output;

  // A box mesh 5 m long at 1 mm (13 million elements; check built it for 6 s and 1 GB, then called it valid).
  std::ifstream beam_in(examples + "beam_empty.yaml");
  std::string beam((std::istreambuf_iterator<char>(beam_in)), std::istreambuf_iterator<char>());
  std::ofstream(dir / "long.yaml") << replaced(beam, "size: [0.020, 0.020, 0.132]",
                                               "size: [5.020, 0.020, 0.132]");
  const MergedCommand long_beam = run_merged("check " + (dir / "long.yaml").string());
  EXPECT_EQ(long_beam.status, 2) << long_beam.output;
  EXPECT_NE(long_beam.output.find("mesh.box.element_size: 42070959 structural DOFs need about 299 GB"),
            std::string::npos)
      << long_beam.output;

  // A damper packing of 0.1 mm spheres on a grid in the cavity (100 x 100 x 400 = 4e6 sites): counted, not
  // made.
  std::string damper = kSmallDamper;
  damper = replaced(damper, "time: {dt: 2.5e-6", "time: {dt: 1.0e-8");
  damper = replaced(damper, "distribution: {d50: 1.0e-3}", "distribution: {d50: 1.0e-4}");
  damper = replaced(damper, "max: [0.005, 0.005, 0.018]", "max: [0.005, 0.005, 0.042]");
  std::ofstream(dir / "fine_damper.yaml") << damper;
  const MergedCommand beyond = run_merged("check " + (dir / "fine_damper.yaml").string());
  EXPECT_EQ(beyond.status, 2) << beyond.output;  // the region reaches beyond the cavity: made, and refused
  EXPECT_NE(beyond.output.find("beyond the cavity"), std::string::npos) << beyond.output;
  damper = replaced(damper, "max: [0.005, 0.005, 0.042]", "max: [0.005, 0.005, 0.018]");
  std::ofstream(dir / "fine_damper.yaml") << damper;
  const MergedCommand counted = run_merged("check " + (dir / "fine_damper.yaml").string());
  EXPECT_EQ(counted.status, 0) << counted.output;
  // 40 x 40 x 160 sites of pitch 0.1 mm; phi = count x (pi/6) D^3 / cavity volume = pi/6.
  EXPECT_NE(counted.output.find("valid damper case, 256000 particles (phi 0.5236"), std::string::npos)
      << counted.output;
  EXPECT_NE(counted.output.find("particles: counted, not generated"), std::string::npos) << counted.output;
  fs::remove_all(dir);
}

}  // namespace
