// `pdamp prepare` end to end: the real binary (PDAMP_BINARY) on a small cavity of large particles. A good
// case writes the packing file (readable by pdamp run as a particle file), its summary and resolved case; a
// density above jamming fails with exit code 1 and the reason; a malformed case is refused with exit code 2
// before anything is written.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace {

using namespace pdamp::testing_cli;

namespace fs = std::filesystem;

// The paper's powder scaled to D50 = 2 mm in a 14 x 14 x 28 mm cavity: about 900 particles, a few seconds.
// (The bed dropped from the grid holds about 0.568 in the cavity's box and jams soon above that with the
// powder's friction: it is compressed with 0.2.)
const std::string kSmallCase = R"(kind: packing
packing_density: 0.58
threads: 1
cavity: {size: [0.014, 0.014, 0.028]}
preparation: {compression: {friction: 0.2}, closing_strain: 0.15}
powder:
  distribution: {d50: 2.0e-3}
)";

std::string with_density(const std::string& value) {
  std::string text = kSmallCase;
  text.replace(text.find("0.58"), 4, value);
  return text;
}

class PrepareCli : public ScratchTest {};

/// The value of `# key: value` in a packing file's header.
double header_number(const std::string& text, const std::string& key) {
  const std::size_t at = text.find("# " + key + ": ");
  if (at == std::string::npos) return -1.0;
  return std::stod(text.substr(at + key.size() + 4));
}

TEST_F(PrepareCli, WritesPackingFileAtTargetDensityThatPdampRunLoads) {
  std::ofstream(dir_ / "small.yaml") << kSmallCase;
  const CommandResult r = pdamp("prepare small.yaml --out out/small.csv --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "") << "--quiet prints nothing";
  for (const char* name : {"small.csv", "small.summary.json", "small.resolved.yaml"}) {
    EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / name)) << name;
  }
  const std::string packing = read_file(dir_ / "out" / "small.csv");
  EXPECT_EQ(packing.rfind("# format: pdamp packing 1\n", 0), 0u) << packing.substr(0, 200);
  EXPECT_NEAR(header_number(packing, "packing_density"), 0.58, 1e-3);
  EXPECT_GT(header_number(packing, "n_particles"), 300.0);
  EXPECT_NE(packing.find("\nid,x,y,z,r\n"), std::string::npos);
  const std::string summary = read_file(dir_ / "out" / "small.summary.json");
  EXPECT_NE(summary.find("\"status\": \"ok\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"peak_rss_mb\": "), std::string::npos) << summary;

  // A powder case takes the file as it is: the particles in a closed box of the cavity's size.
  std::ofstream(dir_ / "settle.yaml") << R"(kind: dem
time: {dt: 5.0e-6, duration: 1.0e-4}
powder: {stiffness: 11284, restitution: 0.4, friction: 0.4}
particles: {file: out/small.csv, max_initial_overlap: 0.1}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
  - {name: top, point: [0, 0, 0.028], normal: [0, 0, -1]}
  - {name: x_min, point: [0, 0, 0], normal: [1, 0, 0]}
  - {name: x_max, point: [0.014, 0, 0], normal: [-1, 0, 0]}
  - {name: y_min, point: [0, 0, 0], normal: [0, 1, 0]}
  - {name: y_max, point: [0, 0.014, 0], normal: [0, -1, 0]}
)";
  const CommandResult check = pdamp("check settle.yaml");
  EXPECT_EQ(check.exit_code, 0) << check.err;
  EXPECT_NE(
      check.out.find("valid powder case, " +
                     std::to_string(static_cast<int>(header_number(packing, "n_particles"))) + " particles"),
      std::string::npos)
      << check.out;
}

TEST_F(PrepareCli, DensityAboveJammingExitsOneWithTheReason) {
  std::ofstream(dir_ / "dense.yaml") << with_density("0.70");
  const CommandResult r = pdamp("prepare dense.yaml --out dense.csv --quiet");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("pdamp prepare: failed: packing_density 0.7 is out of reach"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "dense.csv")) << "no packing file for a failed preparation";
  EXPECT_NE(read_file(dir_ / "dense.summary.json").find("\"status\": \"failed\""), std::string::npos);
}

TEST_F(PrepareCli, MalformedCaseExitsTwoNamingKeyAndValueAndWritesNothing) {
  std::ofstream(dir_ / "bad.yaml") << kSmallCase << "  friction: -0.1\n";
  const CommandResult r = pdamp("prepare bad.yaml --out out/bad.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.yaml: powder.friction: -0.1, must be >= 0"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));

  std::string typo_case = kSmallCase;
  typo_case.replace(typo_case.find("closing_strain"), 14, "compresion_speed");
  std::ofstream(dir_ / "typo.yaml") << typo_case;
  const CommandResult typo = pdamp("prepare typo.yaml --out out/typo.csv");
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("typo.yaml: preparation.compresion_speed: unknown key; allowed here:"),
            std::string::npos)
      << typo.err;
  std::ofstream(dir_ / "dense.yaml") << with_density("0.9");
  EXPECT_EQ(pdamp("prepare dense.yaml").exit_code, 2);
  EXPECT_EQ(pdamp("prepare no_such.yaml").exit_code, 2);
  EXPECT_FALSE(fs::exists(dir_ / "results"));
}

// The target is checked before the preparation runs (issue 13, item 7): a folder given for one target's
// file, or a file given for a list's folder, is a usage error, and nothing is written.
TEST_F(PrepareCli, AnOutOfTheWrongKindIsRefusedBeforeTheRun) {
  std::ofstream(dir_ / "small.yaml") << kSmallCase;
  fs::create_directories(dir_ / "existing");
  const CommandResult folder = pdamp("prepare small.yaml --out existing --quiet");
  EXPECT_EQ(folder.exit_code, 2);
  EXPECT_NE(folder.err.find("--out existing: a folder; a single target writes one packing file"),
            std::string::npos)
      << folder.err;
  EXPECT_TRUE(fs::is_empty(dir_ / "existing"));
  EXPECT_FALSE(fs::exists(dir_ / "existing.summary.json"));
  EXPECT_FALSE(fs::exists(dir_ / "existing.resolved.yaml"));

  std::ofstream(dir_ / "list.yaml") << with_density("[0.57, 0.58]");
  std::ofstream(dir_ / "a_file") << "x";
  const CommandResult file = pdamp("prepare list.yaml --out a_file --quiet");
  EXPECT_EQ(file.exit_code, 2);
  EXPECT_NE(file.err.find("--out a_file: a file of that name exists"), std::string::npos) << file.err;
}

TEST_F(PrepareCli, CheckPrintsThePlanWithoutRunning) {
  std::ofstream(dir_ / "small.yaml") << kSmallCase;
  const CommandResult r = pdamp("prepare small.yaml --check");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("small.yaml: valid packing case, "), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "results"));
  const CommandResult help = pdamp("prepare --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* option : {"--out", "--threads", "--quiet", "--check"}) {
    EXPECT_NE(help.out.find(option), std::string::npos) << option << " missing from\n" << help.out;
  }
}

// The step as a number of steps per shortest contact: it follows the powder (a study that scales its size or
// stiffness keeps the preparation valid), never fewer than 5, and never together with dt.
TEST_F(PrepareCli, StepsPerContactSetsTheStepFromTheShortestContact) {
  auto with_time = [](const std::string& time) {
    std::string text = kSmallCase;
    return text.insert(text.find("cavity:"), "time: {" + time + "}\n");
  };
  std::ofstream(dir_ / "a.yaml") << with_time("steps_per_contact: 7.5");
  const CommandResult r = pdamp("prepare a.yaml --check");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("(7.5 per shortest contact)"), std::string::npos) << r.out;
  std::ofstream(dir_ / "few.yaml") << with_time("steps_per_contact: 4");
  const CommandResult few = pdamp("prepare few.yaml --check");
  EXPECT_EQ(few.exit_code, 2);
  EXPECT_NE(few.err.find("time.steps_per_contact: 4, must be >= 5"), std::string::npos) << few.err;
  std::ofstream(dir_ / "both.yaml") << with_time("steps_per_contact: 7.5, dt: 1.0e-6");
  const CommandResult both = pdamp("prepare both.yaml --check");
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.err.find("give either time.dt or time.steps_per_contact"), std::string::npos) << both.err;
}

// The phases' own settings (docs/prepare.md, "The phases' time steps" and "The rests"): the deposition's
// steps per contact give it its own dt, shown by --check; a gravity ramp needs a weightless compression and
// must end before max_relaxation_time; each refusal names the key and the value.
TEST_F(PrepareCli, TheDepositionsStepAndTheGravityRampAreCheckedAndShown) {
  auto with_preparation = [](const std::string& keys) {
    std::string text = kSmallCase;
    const std::string old = "preparation: {compression: {friction: 0.2}, closing_strain: 0.15}";
    return text.replace(text.find(old), old.size(), "preparation: {closing_strain: 0.15, " + keys + "}");
  };
  std::ofstream(dir_ / "own_dt.yaml")
      << with_preparation("compression: {friction: 0.2}, steps_per_contact: 10") +
             "time: {steps_per_contact: 5}\n";
  const CommandResult own = pdamp("prepare own_dt.yaml --check");
  ASSERT_EQ(own.exit_code, 0) << own.err;
  EXPECT_NE(own.out.find("(5.0 per shortest contact)"), std::string::npos) << own.out;
  // Twice the compression's steps per contact: half its dt.
  const std::size_t at = own.out.find(" dt "), dep = own.out.find("its own dt ");
  ASSERT_NE(dep, std::string::npos) << own.out;
  EXPECT_NEAR(std::stod(own.out.substr(dep + 11)), 0.5 * std::stod(own.out.substr(at + 4)),
              1e-3 * std::stod(own.out.substr(at + 4)))
      << own.out;
  std::ofstream(dir_ / "few_dep.yaml") << with_preparation("steps_per_contact: 4");
  const CommandResult few = pdamp("prepare few_dep.yaml --check");
  EXPECT_EQ(few.exit_code, 2);
  EXPECT_NE(few.err.find("preparation.steps_per_contact: 4, must be >= 5"), std::string::npos) << few.err;
  std::ofstream(dir_ / "ramp_gravity.yaml") << with_preparation("gravity_ramp: 0.02");
  const CommandResult with_gravity = pdamp("prepare ramp_gravity.yaml --check");
  EXPECT_EQ(with_gravity.exit_code, 2);
  EXPECT_NE(with_gravity.err.find("preparation.gravity_ramp: 0.02 s: the weight comes back"),
            std::string::npos)
      << with_gravity.err;
  std::ofstream(dir_ / "ramp_long.yaml") << with_preparation(
      "gravity_ramp: 0.5, max_relaxation_time: 0.25, compression: {friction: 0.2, gravity: false}");
  const CommandResult too_long = pdamp("prepare ramp_long.yaml --check");
  EXPECT_EQ(too_long.exit_code, 2);
  EXPECT_NE(too_long.err.find("preparation.gravity_ramp: 0.5 s, must be shorter than max_relaxation_time"),
            std::string::npos)
      << too_long.err;
  EXPECT_FALSE(fs::exists(dir_ / "results"));
}

// The closed boxes' time step (docs/prepare.md, "The phases' time steps"): at 7.5 steps per shortest contact
// a cohesive box at rest has a tenth of its contacts at the Coulomb limit, not because the packing slides but
// because its rotational modes lie beyond the explicit scheme's damped stability limit; four times the
// rotational inertia from the compression on (preparation.rotational_inertia_scale) halves those modes'
// frequencies, and, as at 15 steps per contact, almost no contact slides. All three share the rain (at 7.5).
// Measured on this 12 x 12 x 40 mm box (D50 2 mm, 625 particles): sliding 0.114 / 0 / 0. The plate pressure
// of so small a box scatters by a third between realisations (6.2 / 6.4 / 8.5 kPa here), so the test holds to
// the sliding; the pressures are compared on the proxy and at full size (docs/prepare.md).
TEST_F(PrepareCli, FourTimesTheRotationalInertiaKeepsAClosedBoxFromSlidingAtTheCoarseStep) {
  const std::string base = R"(kind: packing
packing_density: 0.52
threads: 1
cavity: {size: [0.012, 0.012, 0.04]}
time: {steps_per_contact: STEPS, max_duration: 8}
powder:
  stiffness: 11284
  distribution: {d50: 2.0e-3}
preparation:
  deposition: rain
  surface_energy: 1.36
  rolling_friction: 0.1
  compression: {surface_energy: 1.36, rolling_friction: 0.03, friction: 0.15, gravity: false}
  relaxation_law: deposition
  max_relaxation_time: 1.0
  rotational_inertia_scale: SCALE
  steps_per_contact: 7.5
)";
  auto prepared = [&](const std::string& name, const std::string& steps, const std::string& scale) {
    std::ofstream(dir_ / (name + ".yaml")) << replaced(replaced(base, "STEPS", steps), "SCALE", scale);
    const CommandResult r = pdamp("prepare " + name + ".yaml --out " + name + ".csv --quiet --no-plot");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const std::string text = read_file(dir_ / (name + ".csv"));
    auto field = [&](const std::string& key) {
      const std::size_t at = text.find("# " + key + ": ");
      return at == std::string::npos ? -1.0 : std::stod(text.substr(at + key.size() + 4));
    };
    return std::pair{field("sliding_fraction"), field("top_pressure")};
  };
  const auto [sliding_coarse, plate_coarse] = prepared("coarse", "7.5", "1");
  const auto [sliding_inertia, plate_inertia] = prepared("inertia", "7.5", "4");
  const auto [sliding_fine, plate_fine] = prepared("fine", "15", "1");
  EXPECT_GT(sliding_coarse, 0.05) << "the coarse step's numerical sliding";
  EXPECT_LT(sliding_inertia, 0.005);
  EXPECT_LT(sliding_fine, 0.005);
  EXPECT_GT(plate_inertia, 0.0);
  EXPECT_GT(plate_fine, 0.0);
  std::printf("sliding %.4f / %.4f / %.4f, plate %.5g / %.5g / %.5g Pa\n", sliding_coarse, sliding_inertia,
              sliding_fine, plate_coarse, plate_inertia, plate_fine);
  EXPECT_NE(read_file(dir_ / "inertia.csv").find("rotational_inertia_scale: 4"), std::string::npos);

  std::ofstream(dir_ / "light.yaml") << replaced(replaced(base, "STEPS", "7.5"), "SCALE", "0.5");
  const CommandResult light = pdamp("prepare light.yaml --check");
  EXPECT_EQ(light.exit_code, 2);
  EXPECT_NE(light.err.find("preparation.rotational_inertia_scale: 0.5"), std::string::npos) << light.err;
}

// --bed-cache (docs/prepare.md, "The bed cache"): a deposition at its own stiffness is saved by the first
// preparation and read by the next, which writes the same packings to the byte; a deposition at the powder's
// own stiffness has nothing to save, and the option is refused.
TEST_F(PrepareCli, BedCacheSavesTheDepositionAndTheNextPreparationReadsIt) {
  std::ofstream(dir_ / "own.yaml") << R"(kind: packing
packing_density: [0.57, 0.59]
threads: 1
cavity: {size: [0.014, 0.014, 0.028]}
preparation: {stiffness: 11284, compression: {friction: 0.1}, closing_strain: 0.15}
powder:
  stiffness: 22568
  distribution: {d50: 2.0e-3}
)";
  const CommandResult first = pdamp("prepare own.yaml --out a --bed-cache beds --quiet");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  std::vector<fs::path> beds;
  for (const auto& entry : fs::directory_iterator(dir_ / "beds")) beds.push_back(entry.path());
  ASSERT_EQ(beds.size(), 1u);
  EXPECT_EQ(beds.front().filename().string().rfind("bed_", 0), 0u) << beds.front();
  EXPECT_NE(read_file(dir_ / "a" / "summary.json").find("\"from_bed_cache\": false"), std::string::npos);

  const CommandResult second = pdamp("prepare own.yaml --out b --bed-cache beds --quiet");
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_NE(read_file(dir_ / "b" / "summary.json").find("\"from_bed_cache\": true"), std::string::npos);
  for (const char* name : {"packing_phi0.570.csv", "packing_phi0.590.csv", "compression.csv"}) {
    const std::string made = read_file(dir_ / "a" / name);
    EXPECT_FALSE(made.empty()) << name;
    EXPECT_EQ(read_file(dir_ / "b" / name), made) << name;
  }

  std::ofstream(dir_ / "small.yaml") << kSmallCase;
  const CommandResult plain = pdamp("prepare small.yaml --out c.csv --bed-cache beds --quiet");
  EXPECT_EQ(plain.exit_code, 2);
  EXPECT_NE(plain.err.find("--bed-cache beds: the deposition of small.yaml has the powder's own stiffness"),
            std::string::npos)
      << plain.err;
  EXPECT_FALSE(fs::exists(dir_ / "c.csv"));
}

}  // namespace
