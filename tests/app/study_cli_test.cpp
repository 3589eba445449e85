// `pdamp study`, end to end: the real binary (PDAMP_BINARY) runs small studies of a tiny cantilever (80 hex8,
// 400 steps, a fraction of a second per variant) and of a 30-particle powder case. A study tabulates one row
// per variant with its varied values; the peak tip displacement is linear in the load and falls with the
// stiffness; a rerun skips what is done and redoes what was deleted, failed or changed; bad keys and values
// are refused before anything is written; running variants side by side changes nothing.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace {

using namespace pdamp::testing_cli;

namespace fs = std::filesystem;

// A steel cantilever 4 x 4 x 40 mm, h = 2 mm, pushed sideways by a pressure ramped over 0.4 ms, held, and
// released at 0.5 ms; 1 ms in all. The load history comes from a file next to the case, so a variant written
// elsewhere only runs if the study made that path absolute.
const std::string kBeam = R"(kind: structure
time: {dt: 2.5e-6, duration: 1.0e-3, rho_inf: 0.8}
mesh:
  box: {size: [0.004, 0.004, 0.040], element_size: 0.002}
material: {density: 8000, youngs_modulus: 175.0e9, poisson: 0.27}
clamp: [{node_set: clamp}]
loads:
  - {face_set: load, pressure: 1.0e5, curve_file: ramp.csv}
monitor: monitor
output: {snapshot_interval: 0}
)";
const std::string kRamp = "t,factor\n0,0\n4.0e-4,1\n5.0e-4,1\n5.0e-4,0\n";

// Three loads at two stiffnesses; wall_s is left out so that tables of separate runs compare equal.
const std::string kLoadStudy = R"(kind: study
base: cases/beam.yaml
vary:
  loads[0].pressure: [0.5e5, 1.0e5, 2.0e5]
  material.youngs_modulus: [175.0e9, 350.0e9]
collect: [status, n_elements, mass_kg, monitor.peak_ux]
plot: {y: [monitor.peak_ux]}
)";

// 30 particles in a 3 mm layer thrown at a floor at 1 m/s, for 1 ms (400 steps): every seed has collisions.
const std::string kPowder = R"(kind: dem
time: {dt: 2.5e-6, duration: 1.0e-3}
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4}
particles:
  generate:
    distribution: {d50: 1.0e-3, sigma: 0.2707, r_min: 0.353414e-3, r_max: 0.707385e-3}
    arrangement: random
    count: 30
    region: {min: [0, 0, 0], max: [0.006, 0.006, 0.003]}
    velocity: [0, 0, -1.0]
    seed: 3
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
output: {series_interval: 2.5e-5, snapshot_interval: 0}
)";

using Row = std::map<std::string, std::string>;

/// A CSV file with a header line as rows keyed by column name (no quoted fields needed here).
std::vector<Row> read_csv(const fs::path& path, std::vector<std::string>* header = nullptr) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> columns;
  std::vector<Row> rows;
  if (!std::getline(in, line)) return rows;
  std::stringstream head(line);
  for (std::string name; std::getline(head, name, ',');) columns.push_back(name);
  while (std::getline(in, line)) {
    std::stringstream cells(line);
    Row row;
    std::string cell;
    for (const std::string& name : columns) {
      if (!std::getline(cells, cell, ',')) cell.clear();
      row[name] = cell;
    }
    rows.push_back(row);
  }
  if (header) *header = columns;
  return rows;
}

bool has_matplotlib() {
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  return std::system((python + " -c 'import matplotlib' >/dev/null 2>&1").c_str()) == 0;
}

class StudyCli : public ScratchTest {
 protected:
  void SetUp() override {
    ScratchTest::SetUp();
    fs::create_directories(dir_ / "cases");
    write("cases/beam.yaml", kBeam);
    write("cases/ramp.csv", kRamp);
    write("cases/powder.yaml", kPowder);
    write("loads.yaml", kLoadStudy);
  }

  /// Expects `study` to be refused with exit code 2, a message holding every one of `expected`, and no
  /// output folder.
  void expect_refused(const std::string& study, const std::vector<std::string>& expected) const {
    write("bad.yaml", study);
    fs::remove_all(dir_ / "bad_out");
    const CommandResult r = pdamp("study bad.yaml --out bad_out");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    for (const std::string& text : expected) EXPECT_NE(r.err.find(text), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "bad_out")) << "a refused study must not create its output folder";
  }
};

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST_F(StudyCli, TableHasOneRowPerVariantAndPeakTipDisplacementIsLinearInLoad) {
  const CommandResult r = pdamp("study loads.yaml --out out --jobs 2");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  std::vector<std::string> header;
  const std::vector<Row> rows = read_csv(dir_ / "out" / "study.csv", &header);
  const std::vector<std::string> expected_header{
      "label",      "loads[0].pressure", "material.youngs_modulus", "status",
      "n_elements", "mass_kg",           "monitor.peak_ux"};
  EXPECT_EQ(header, expected_header);
  ASSERT_EQ(rows.size(), 6u);

  // The Cartesian product, first key slowest, with the values as written in the study.
  const std::vector<std::string> pressures{"0.5e5", "0.5e5", "1.0e5", "1.0e5", "2.0e5", "2.0e5"};
  const std::vector<std::string> moduli{"175.0e9", "350.0e9", "175.0e9", "350.0e9", "175.0e9", "350.0e9"};
  std::map<std::string, double> peak;  // by pressure and modulus
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& row = rows[k];
    EXPECT_EQ(row.at("loads[0].pressure"), pressures[k]);
    EXPECT_EQ(row.at("material.youngs_modulus"), moduli[k]);
    EXPECT_EQ(row.at("status"), "ok") << row.at("label");
    // The variant's log holds what pdamp run says (it runs without --quiet, so a long one shows progress).
    EXPECT_NE(
        read_file(dir_ / "out" / "variants" / row.at("label") / "run.log").find("pdamp run: results in"),
        std::string::npos)
        << row.at("label");
    EXPECT_EQ(row.at("n_elements"), "80");
    EXPECT_NEAR(std::stod(row.at("mass_kg")), 8000 * 0.004 * 0.004 * 0.040, 1e-12);
    EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / "variants" / row.at("label") / "monitor.csv"));
    peak[pressures[k] + "/" + moduli[k]] = std::stod(row.at("monitor.peak_ux"));
  }
  // Small deformations: the response is linear in the load (to the Newton tolerance); a stiffer beam moves
  // less.
  for (const char* modulus : {"175.0e9", "350.0e9"}) {
    const double reference = peak[std::string("1.0e5/") + modulus];
    ASSERT_GT(reference, 1e-6) << "the load must move the tip";
    EXPECT_NEAR(peak[std::string("0.5e5/") + modulus] / reference, 0.5, 1e-3) << modulus;
    EXPECT_NEAR(peak[std::string("2.0e5/") + modulus] / reference, 2.0, 2e-3) << modulus;
  }
  for (const char* pressure : {"0.5e5", "1.0e5", "2.0e5"}) {
    const double soft = peak[std::string(pressure) + "/175.0e9"],
                 stiff = peak[std::string(pressure) + "/350.0e9"];
    EXPECT_LT(stiff, 0.7 * soft) << pressure;
    EXPECT_GT(stiff, 0.3 * soft) << pressure;
  }

  // The variant's case names the load file from its own folder (docs/workflow.md, "Paths in records"); the
  // Markdown table has a row per variant.
  const std::string variant_case = read_file(dir_ / "out" / "variants" / rows[0].at("label") / "case.yaml");
  EXPECT_NE(variant_case.find("curve_file: ../../../cases/ramp.csv"), std::string::npos) << variant_case;
  const std::string table = read_file(dir_ / "out" / "study.md");
  for (const Row& row : rows)
    EXPECT_NE(table.find("| " + row.at("label") + " |"), std::string::npos) << table;
  EXPECT_NE(r.err.find("[6/6]"), std::string::npos) << "progress: variants done / total\n" << r.err;

  if (has_matplotlib()) {
    for (const char* png : {"decay.png", "trend.png"}) {
      ASSERT_TRUE(fs::is_regular_file(dir_ / "out" / png)) << png << "\n" << r.err;
      EXPECT_GT(fs::file_size(dir_ / "out" / png), 10000u) << png;
      EXPECT_EQ(read_file(dir_ / "out" / png).substr(1, 3), "PNG") << png;
    }
  }
}

TEST_F(StudyCli, TwoJobsGiveTheSameTableAsOne) {
  const CommandResult one = pdamp("study loads.yaml --out one --jobs 1 --no-plot");
  const CommandResult two = pdamp("study loads.yaml --out two --jobs 2 --no-plot");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const std::string table = read_file(dir_ / "one" / "study.csv");
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 7);
  EXPECT_EQ(table, read_file(dir_ / "two" / "study.csv"));
  for (const Row& row : read_csv(dir_ / "one" / "study.csv")) {
    const fs::path monitor = fs::path("variants") / row.at("label") / "monitor.csv";
    EXPECT_EQ(read_file(dir_ / "one" / monitor), read_file(dir_ / "two" / monitor)) << monitor;
  }
  EXPECT_FALSE(fs::exists(dir_ / "one" / "decay.png")) << "--no-plot";
}

TEST_F(StudyCli, RerunSkipsFinishedVariantsAndRedoesDeletedFailedOrChangedOnes) {
  // The second load inverts elements at once: that variant fails, the others finish, the study exits 1.
  const std::string study = R"(kind: study
base: cases/beam.yaml
vary:
  loads[0].pressure: [1.0e5, 1.0e12, 2.0e5, 3.0e5]
label: "p{index}"
collect: [status, monitor.peak_ux]
)";
  write("resume.yaml", study);
  const CommandResult first = pdamp("study resume.yaml --out out --jobs 2");
  EXPECT_EQ(first.exit_code, 1) << first.err;
  EXPECT_NE(first.out.find("failed: p2"), std::string::npos) << first.out;
  std::vector<Row> rows = read_csv(dir_ / "out" / "study.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].at("status"), "ok");
  EXPECT_EQ(rows[1].at("status"), "failed");
  EXPECT_EQ(rows[2].at("status"), "ok");
  EXPECT_EQ(rows[3].at("status"), "ok");
  EXPECT_NE(read_file(dir_ / "out" / "variants" / "p2" / "run.log").find("failed"), std::string::npos);

  const fs::path variants = dir_ / "out" / "variants";
  const auto p1_time = fs::last_write_time(variants / "p1" / "summary.json");
  const auto p4_time = fs::last_write_time(variants / "p4" / "summary.json");
  fs::remove_all(variants / "p3");
  write("resume.yaml", replaced(study, "1.0e12", "1.5e5"));  // p2's case changes, the others' do not
  const CommandResult second = pdamp("study resume.yaml --out out --jobs 2");
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_NE(second.err.find("skip p1 "), std::string::npos) << second.err;
  EXPECT_NE(second.err.find("skip p4 "), std::string::npos) << second.err;
  EXPECT_EQ(second.err.find("skip p2 "), std::string::npos) << second.err;
  EXPECT_EQ(second.err.find("skip p3 "), std::string::npos) << second.err;
  EXPECT_NE(second.err.find("running 2 "), std::string::npos) << second.err;
  EXPECT_EQ(fs::last_write_time(variants / "p1" / "summary.json"), p1_time) << "p1 was run again";
  EXPECT_EQ(fs::last_write_time(variants / "p4" / "summary.json"), p4_time) << "p4 was run again";

  rows = read_csv(dir_ / "out" / "study.csv");
  ASSERT_EQ(rows.size(), 4u);
  const double reference = std::stod(rows[0].at("monitor.peak_ux"));
  const double factors[] = {1.0, 1.5, 2.0, 3.0};
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(rows[k].at("status"), "ok") << rows[k].at("label");
    EXPECT_NEAR(std::stod(rows[k].at("monitor.peak_ux")) / reference, factors[k], 3e-3)
        << rows[k].at("label");
  }
}

// The records name their files relative to their own folders (docs/workflow.md, "Paths in records"): no file
// of the study holds the machine's path to it, and the study moved elsewhere (a clone of the repository that
// holds it) goes on from there and runs nothing again; its variants still find the base case's load file.
TEST_F(StudyCli, AStudyMovedElsewhereGoesOnWithoutRunningAgain) {
  fs::create_directories(dir_ / "a" / "cases");
  write("a/cases/beam.yaml", kBeam);
  write("a/cases/ramp.csv", kRamp);
  write("a/loads.yaml", kLoadStudy);
  const CommandResult first = pdamp("study a/loads.yaml --out a/out --no-plot");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const std::string here = fs::absolute(dir_).lexically_normal().string();
  int files = 0;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir_ / "a" / "out")) {
    if (!e.is_regular_file()) continue;
    ++files;
    EXPECT_EQ(read_file(e.path()).find(here), std::string::npos) << e.path() << " names " << here;
  }
  EXPECT_GT(files, 20);
  fs::rename(dir_ / "a", dir_ / "b");
  const CommandResult second = pdamp("study b/loads.yaml --out b/out --no-plot");
  ASSERT_EQ(second.exit_code, 0) << second.err;
  std::size_t skipped = 0;
  for (std::size_t at = second.err.find("skip "); at != std::string::npos;
       at = second.err.find("skip ", at + 1))
    ++skipped;
  EXPECT_EQ(skipped, 6u) << second.err;
  EXPECT_NE(second.err.find("6 done before; running 0 "), std::string::npos) << second.err;
  // A variant run again in the new place finds the load file through its case's relative name.
  fs::remove_all(dir_ / "b" / "out" / "variants" / "E175000000000_p100000");
  const CommandResult third = pdamp("study b/loads.yaml --out b/out --no-plot");
  ASSERT_EQ(third.exit_code, 0) << third.err;
  const std::vector<Row> rows = read_csv(dir_ / "b" / "out" / "study.csv");
  ASSERT_EQ(rows.size(), 6u);
  for (const Row& row : rows) EXPECT_EQ(row.at("status"), "ok") << row.at("label");
}

TEST_F(StudyCli, UnknownVaryKeyIsRefusedWithTheKeysAllowedThere) {
  expect_refused(replaced(kLoadStudy, "material.youngs_modulus:", "material.young_modulus:"),
                 {"bad.yaml: vary.material.young_modulus:", "is not a key of the base case",
                  "keys under material: density, poisson, youngs_modulus"});
  EXPECT_FALSE(fs::exists(dir_ / "bad_out" / "study.csv"));
  expect_refused(replaced(kLoadStudy, "loads[0].pressure", "loads[1].pressure"),
                 {"vary.loads[1].pressure: loads of the base case", "has 1 entry"});
}

TEST_F(StudyCli, BadValuesAreRefusedNamingTheKeyPathAndValue) {
  expect_refused(replaced(kLoadStudy, "[175.0e9, 350.0e9]", "[]"),
                 {"vary.material.youngs_modulus: an empty list, expected at least one value"});
  expect_refused(
      replaced(kLoadStudy, "[175.0e9, 350.0e9]", "[175.0e9, stiff]"),
      {"vary.material.youngs_modulus[1]: 'stiff', expected a number like the base case's 175.0e9"});
  expect_refused(replaced(kLoadStudy, "[175.0e9, 350.0e9]", "175.0e9"),
                 {"vary.material.youngs_modulus: '175.0e9', expected a list of values"});
  // The case's own rules, through `pdamp check` of every variant: the label, the value and the reason.
  expect_refused(replaced(kLoadStudy, "[175.0e9, 350.0e9]", "[175.0e9, -1]"),
                 {"3 of 6 variants are not valid cases", "variant pressure_0.5e5-youngs_modulus_-1",
                  "material.youngs_modulus: -1, must be > 0"});
  expect_refused(replaced(kLoadStudy, "vary:", "combine: zip\nvary:"),
                 {"combine: zip needs lists of equal length", "has 3 values", "has 2"});
  expect_refused(replaced(kLoadStudy, "plot: {y: [monitor.peak_ux]}", "plot: {y: [zeta_1]}"),
                 {"plot.y[0]: 'zeta_1' is not collected"});
  expect_refused(replaced(kLoadStudy, "collect:", "colect:"), {"colect: unknown key; allowed here:"});
}

TEST_F(StudyCli, PowderCaseWithSeedsHasOneRowPerSeedAndTheirMean) {
  write("powder_study.yaml", R"(kind: study
base: cases/powder.yaml
vary:
  powder.friction: [0.2, 0.4]
seeds: [1, 2]
seed_key: particles.generate.seed
label: "mu{powder.friction}_s{seed}"
collect: [status, n_particles, energy.dissipated_total]
)");
  const CommandResult r = pdamp("study powder_study.yaml --out out --jobs 2 --no-plot");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<Row> rows = read_csv(dir_ / "out" / "study.csv");
  ASSERT_EQ(rows.size(), 4u);
  const std::vector<std::string> labels{"mu0.2_s1", "mu0.2_s2", "mu0.4_s1", "mu0.4_s2"};
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(rows[k].at("label"), labels[k]);
    EXPECT_EQ(rows[k].at("seed"), k % 2 == 0 ? "1" : "2");
    EXPECT_EQ(rows[k].at("n_particles"), "30");
    EXPECT_GT(std::stod(rows[k].at("energy.dissipated_total")), 0.0) << "the particles hit the floor";
    const std::string variant_case = read_file(dir_ / "out" / "variants" / labels[k] / "case.yaml");
    EXPECT_NE(variant_case.find(std::string("seed: ") + (k % 2 == 0 ? "1" : "2")), std::string::npos);
  }
  // Different seeds place the particles differently: the dissipated energy differs.
  EXPECT_NE(rows[0].at("energy.dissipated_total"), rows[1].at("energy.dissipated_total"));
  EXPECT_NE(read_file(dir_ / "out" / "study.md").find("## Over seeds"), std::string::npos);
}

// A study that prepares its packings once: two targets from one bed (D50 2 mm, a 14 x 14 x 28 mm cavity),
// then a powder case per packing that reads its file from {prepared}. The rerun skips the preparation.
TEST_F(StudyCli, PreparesThePackingsOnceAndEachVariantReadsItsFile) {
  write("cases/packing.yaml", R"(kind: packing
packing_density: [0.57, 0.59]
threads: 1
cavity: {size: [0.014, 0.014, 0.028]}
preparation: {compression: {friction: 0.1}, closing_strain: 0.15}
powder:
  distribution: {d50: 2.0e-3}
)");
  write("cases/settle.yaml", R"(kind: dem
time: {dt: 5.0e-6, duration: 2.0e-4}
powder: {stiffness: 11284, restitution: 0.4, friction: 0.4}
particles: {file: "{prepared}/packing_phi0.570.csv", max_initial_overlap: 0.2}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
  - {name: top, point: [0, 0, 0.028], normal: [0, 0, -1]}
  - {name: x_min, point: [0, 0, 0], normal: [1, 0, 0]}
  - {name: x_max, point: [0.014, 0, 0], normal: [-1, 0, 0]}
  - {name: y_min, point: [0, 0, 0], normal: [0, 1, 0]}
  - {name: y_max, point: [0, 0.014, 0], normal: [0, -1, 0]}
output: {snapshot_interval: 0}
)");
  write("prepared.yaml", R"(kind: study
base: cases/settle.yaml
prepare: cases/packing.yaml
vary:
  particles.file: ["{prepared}/packing_phi0.570.csv", "{prepared}/packing_phi0.590.csv"]
label: "{particles.file|stem}"
collect: [status, n_particles]
)");
  const CommandResult first = pdamp("study prepared.yaml --out out --no-plot");
  ASSERT_EQ(first.exit_code, 0) << first.err << first.out;
  EXPECT_NE(first.err.find("preparing the packings of"), std::string::npos) << first.err;
  for (const char* name : {"packing_phi0.570.csv", "packing_phi0.590.csv", "summary.json", "case.yaml"})
    EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / "packings" / name)) << name;
  const std::string table = read_file(dir_ / "out" / "study.csv");
  EXPECT_NE(table.find("packing_phi0.570,"), std::string::npos) << table;
  EXPECT_NE(table.find("packing_phi0.590,"), std::string::npos) << table;
  // The denser packing holds more particles: each variant read its own file.
  std::istringstream rows(table);
  std::string header, row1, row2;
  std::getline(rows, header), std::getline(rows, row1), std::getline(rows, row2);
  auto count_of = [](const std::string& row) { return std::stod(row.substr(row.rfind(',') + 1)); };
  EXPECT_GT(count_of(row2), count_of(row1)) << table;
  const CommandResult second = pdamp("study prepared.yaml --out out --no-plot");
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_NE(second.err.find("skip the preparation (done before, case unchanged)"), std::string::npos)
      << second.err;
  // (The checks of what counts as an edit share this test's preparation, which takes most of its time.)
  // Comments, block instead of flow layout, another key order and another spelling of a number leave the
  // case as it was: still done, the variants too.
  write("cases/packing.yaml", R"(# the small test's cavity, the same case written differently
packing_density: [0.57, 0.59]
kind: packing
threads: 1
cavity:
  size: [0.014, 0.014, 0.028]
preparation:
  closing_strain: 0.150
  compression:
    friction: 1.0e-1
powder:
  distribution: {d50: 2.0e-3}
)");
  const CommandResult rewritten = pdamp("study prepared.yaml --out out --dry-run");
  ASSERT_EQ(rewritten.exit_code, 0) << rewritten.err;
  EXPECT_NE(rewritten.out.find("done     packings of"), std::string::npos) << rewritten.out;
  EXPECT_NE(rewritten.out.find("2 done; would run 0"), std::string::npos) << rewritten.out;
  // A changed value: the packings and every variant are redone.
  const std::string packing = read_file(dir_ / "cases" / "packing.yaml");
  auto write_with_friction = [&](const std::string& value) {
    std::string edited = packing;
    edited.replace(edited.find("friction: 1.0e-1"), 16, "friction: " + value);
    write("cases/packing.yaml", edited);
  };
  write_with_friction("0.12");
  const CommandResult edited = pdamp("study prepared.yaml --out out --dry-run");
  ASSERT_EQ(edited.exit_code, 0) << edited.err;
  EXPECT_NE(edited.out.find("prepare  packings of"), std::string::npos) << edited.out;
  EXPECT_NE(edited.out.find("0 done; would run 2"), std::string::npos) << edited.out;
  // An edit that makes the case invalid is refused before the packings prepared earlier are removed.
  write_with_friction("-0.1");
  const CommandResult refused = pdamp("study prepared.yaml --out out --no-plot");
  EXPECT_NE(refused.exit_code, 0) << refused.err;
  EXPECT_NE(refused.err.find("friction"), std::string::npos) << refused.err;
  EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / "packings" / "packing_phi0.570.csv"));
}

TEST_F(StudyCli, DryRunListsTheVariantsAndWritesNothing) {
  const CommandResult r = pdamp("study loads.yaml --out out --dry-run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("6 variants of the structure case"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pressure_2.0e5-youngs_modulus_350.0e9"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// scripts/plot_study.py's error bars: several seeds at an x span their smallest to largest value; a single
// realisation gets the seed spread given by --spread, centred on it; a spread that is not a number is
// refused.
TEST_F(StudyCli, PlotErrorBarsSpanTheSeedsOrTheGivenSpread) {
  const std::string script = std::string(PDAMP_SOURCE_DIR) + "/scripts";
  write("bars.py", "import sys\nsys.path.insert(0, " + quoted(script) + R"()
import plot_study as p
by_x = {"0.5": [1.0, 2.0, 6.0], "0.6": [4.0]}
mean, low, high = p.error_bars(by_x, ["0.5", "0.6"])
assert mean == [3.0, 4.0] and low == [2.0, 0.0] and high == [3.0, 0.0], (mean, low, high)
mean, low, high = p.error_bars(by_x, ["0.5", "0.6"], 0.5)
assert mean == [3.0, 4.0] and low == [2.0, 0.25] and high == [3.0, 0.25], (mean, low, high)
assert p.parse_spread("zeta_1=0.0128,zeta_bar_5=0.0112") == {"zeta_1": 0.0128, "zeta_bar_5": 0.0112}
print("bars ok")
)");
  const CommandResult bars = shell(python() + " bars.py");
  ASSERT_EQ(bars.exit_code, 0) << bars.out << bars.err;
  EXPECT_NE(bars.out.find("bars ok"), std::string::npos);
  write("study.csv", "label,phi,zeta_1,status\na,0.5,0.1,ok\n");
  const CommandResult bad = shell(python() + " " + quoted(script + "/plot_study.py") +
                                  " study.csv variants --x phi --y zeta_1 --trend t.png --spread zeta_1=abc");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--spread 'zeta_1=abc'"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "t.png"));
}

}  // namespace
