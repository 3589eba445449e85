// The pdamp command line, end to end: the real binary (PDAMP_BINARY) run on tiny cases in a scratch folder. A
// good case leaves a complete output folder whose energy ledger closes; a bad one is refused before anything
// is written, with the key and value on stderr and exit code 2; the result does not depend on the thread
// count.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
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

// 50 particles thrown at 0.5 m/s (plus up to 0.2 m/s at random) into a 6 mm box: within 1000 steps of 2.5 us
// they hit the floor and each other, so the run dissipates energy and the ledger has something to close
// against.
const std::string kGoodCase = R"(kind: dem
time:
  dt: 2.5e-6
  duration: 2.5e-3
gravity: [0, 0, -9.81]
powder:
  density: 8000
  stiffness: 5642
  restitution: 0.4
  friction: 0.4
particles:
  generate:
    distribution: {d50: 1.0e-3, sigma: 0.2707, r_min: 0.353414e-3, r_max: 0.707385e-3}
    arrangement: random
    count: 50
    region: {min: [0, 0, 0], max: [0.006, 0.006, 0.006]}
    velocity: [0, 0, -0.5]
    random_velocity: 0.2
    seed: 3
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
  - {name: x_min, point: [0, 0, 0], normal: [1, 0, 0]}
  - {name: x_max, point: [0.006, 0, 0], normal: [-1, 0, 0]}
  - {name: y_min, point: [0, 0, 0], normal: [0, 1, 0]}
  - {name: y_max, point: [0, 0.006, 0], normal: [0, -1, 0]}
output:
  series_interval: 2.5e-5
  snapshot_interval: 1.0e-3
  trace: [0, 7]
)";

std::string with_negative_friction() {
  std::string text = kGoodCase;
  text.replace(text.find("friction: 0.4"), 13, "friction: -0.1");
  return text;
}

class Cli : public ScratchTest {
 protected:
  void SetUp() override {
    ScratchTest::SetUp();
    write("good.yaml", kGoodCase);
    write("bad.yaml", with_negative_friction());
  }
};

std::string first_line(const std::string& text) {
  return text.substr(0, text.find('\n'));
}

std::size_t count_lines(const std::string& text) {
  std::size_t n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

TEST_F(Cli, RunWritesCompleteOutputFolderWithClosingLedger) {
  const CommandResult r = pdamp("run good.yaml --out out --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "") << "--quiet must print nothing on stdout";
  const fs::path out = dir_ / "out";
  for (const char* name : {"config.resolved.yaml", "summary.json", "energy.csv", "walls.csv", "particles.pvd",
                           "trajectories.csv"}) {
    EXPECT_TRUE(fs::is_regular_file(out / name)) << name << " missing";
  }
  std::size_t n_vtu = 0;
  for (const auto& entry : fs::directory_iterator(out)) n_vtu += entry.path().extension() == ".vtu";
  EXPECT_GE(n_vtu, 2u);

  // energy.csv: t first, then the ledger, one row per series interval from t = 0 to t = 2.5 ms (101 rows).
  const std::string energy = read_file(out / "energy.csv");
  EXPECT_EQ(energy.rfind("t,", 0), 0u) << first_line(energy);
  EXPECT_NE(first_line(energy).find(",closure"), std::string::npos) << first_line(energy);
  EXPECT_GE(count_lines(energy), 1u + 100u);
  EXPECT_LE(count_lines(energy), 1u + 102u);
  const std::string walls = read_file(out / "walls.csv");
  EXPECT_EQ(first_line(walls).rfind("t,floor_fx,floor_fy,floor_fz,floor_dx,floor_dy,floor_dz,x_min_fx", 0),
            0u)
      << first_line(walls);
  EXPECT_EQ(count_lines(walls), count_lines(energy));

  // summary.json, read by Python's json module: valid JSON, status ok, and the energy ledger closes.
  std::ofstream(dir_ / "summary.py")
      << "import json,sys\n"
         "d = json.load(open(sys.argv[1]))\n"
         "assert 1 < d['peak_rss_mb'] < 24 * 1024, d['peak_rss_mb']\n"
         "print(d['status'], d['n_particles'], d['n_steps'],\n"
         "      d['closure_relative_to_dissipated'], d['energy']['dissipated_total'])\n";
  const CommandResult s = shell(python() + " summary.py out/summary.json");
  ASSERT_EQ(s.exit_code, 0) << s.err << read_file(out / "summary.json");
  std::istringstream fields(s.out);
  std::string status;
  int n_particles = 0, n_steps = 0;
  double closure = 1.0, dissipated = 0.0;
  ASSERT_TRUE(fields >> status >> n_particles >> n_steps >> closure >> dissipated) << s.out;
  EXPECT_EQ(status, "ok");
  EXPECT_EQ(n_particles, 50);
  EXPECT_EQ(n_steps, 1000);
  EXPECT_GT(dissipated, 0.0) << "no contact dissipated energy: the closure check below would be empty";
  EXPECT_LT(closure, 1e-2);

  // The resolved configuration echoes the case with its defaults.
  const std::string resolved = read_file(out / "config.resolved.yaml");
  EXPECT_NE(resolved.find("poisson: 0.27"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("shortest_contact_time:"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("threads: 1"), std::string::npos) << resolved;

  // Snapshots read back with meshio hold every particle.
  const CommandResult pvd =
      shell(python() + " " + quoted(std::string(PDAMP_SOURCE_DIR) + "/tests/app/check_vtu.py") +
            " out/particles.pvd");
  ASSERT_EQ(pvd.exit_code, 0) << pvd.err;
  std::istringstream datasets(pvd.out);
  std::string word, file;
  double time = -1.0;
  int part = -1, n_points = 0;
  std::size_t n_datasets = 0;
  while (datasets >> word >> time >> part >> file >> n_points) {
    ++n_datasets;
    EXPECT_EQ(word, "dataset");
    EXPECT_EQ(n_points, 50) << file;
    EXPECT_GE(time, 0.0);
    EXPECT_LE(time, 2.5e-3 + 1e-12);
  }
  EXPECT_EQ(n_datasets, n_vtu) << pvd.out;
}

// trajectories.csv follows its particles by id although the engine sorts them at every list build: each
// traced particle's last row is where the last snapshot has the particle of that id, and the dem
// max_overlap_m is the run's largest overlap, not the final state's (issue 13, item 10).
TEST_F(Cli, TrajectoriesFollowTheirParticlesAndMaxOverlapIsTheRunsLargest) {
  ASSERT_EQ(pdamp("run good.yaml --out out --quiet --no-plot").exit_code, 0);
  write("follow.py", R"(import csv, json, meshio, numpy
rows = list(csv.DictReader(open("out/trajectories.csv")))
last = max(float(r["t"]) for r in rows)
mesh = meshio.read("out/particles_00003.vtu")  # the last snapshot, at the end
ids = mesh.point_data["id"].astype(int)
for traced in (0, 7):
    row = [r for r in rows if int(float(r["id"])) == traced and float(r["t"]) == last][0]
    x = numpy.array([float(row["x"]), float(row["y"]), float(row["z"])])
    at = mesh.points[list(ids).index(traced)]
    assert numpy.allclose(x, at, rtol=0, atol=1e-12), (traced, x, at)
s = json.load(open("out/summary.json"))
assert s["max_overlap_m"] >= s["max_overlap_end_m"], (s["max_overlap_m"], s["max_overlap_end_m"])
assert s["max_overlap_m"] > 2 * s["max_overlap_end_m"], ("impacts overlap more than the bed at rest", s)
print("ok")
)");
  const CommandResult check = shell(python() + " follow.py");
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
}

// A folder that holds a run is not run into again by accident (issue 13, item 1): a second run is refused
// naming --force, and writes nothing; with --force the first run's files go (its extra snapshots and
// trajectories.csv too) and files that are not pdamp's stay. A file given as --out is a usage error.
TEST_F(Cli, AFolderHoldingARunIsRefusedUnlessForcedAndForceRemovesOnlyPdampsFiles) {
  ASSERT_EQ(pdamp("run good.yaml --out out --quiet --no-plot").exit_code, 0);
  const fs::path out = dir_ / "out";
  write("out/notes.txt", "mine");
  write("out/particles_99999.vtu", "a snapshot of the first run that the second does not write");
  const std::string summary_before = read_file(out / "summary.json");

  const CommandResult again = pdamp("run good.yaml --out out --quiet --no-plot");
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("--out out: holds an earlier run"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("--force"), std::string::npos) << again.err;
  EXPECT_EQ(read_file(out / "summary.json"), summary_before) << "a refused run writes nothing";

  std::string no_trace = kGoodCase;
  no_trace.erase(no_trace.find("  trace: [0, 7]\n"));
  write("no_trace.yaml", no_trace);
  const CommandResult forced = pdamp("run no_trace.yaml --out out --force --no-plot");
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_NE(forced.out.find("--force: removed"), std::string::npos) << forced.out;
  EXPECT_FALSE(fs::exists(out / "particles_99999.vtu"));
  EXPECT_FALSE(fs::exists(out / "trajectories.csv")) << "the first run's trace must not stay";
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_EQ(read_file(out / "notes.txt"), "mine");

  write("a_file", "x");
  const CommandResult file = pdamp("run good.yaml --out a_file --quiet");
  EXPECT_EQ(file.exit_code, 2);
  EXPECT_NE(file.err.find("--out a_file: a file of that name exists"), std::string::npos) << file.err;
  EXPECT_EQ(file.err.find("internal error"), std::string::npos) << file.err;
}

// A state that is no longer finite ends the run within the step (issue 13, item 2): a particle thrown at
// 1e300 m/s overflows its wall contact's force. Exit 1, summary.json failed with the step, the time and the
// particle, a last snapshot, and no "ok".
TEST_F(Cli, AStateThatIsNoLongerFiniteStopsTheRunNamingStepAndParticle) {
  write("thrown.csv", "id,x,y,z,r,vx\n0,0.001,0.003,0.003,5e-4,1e300\n1,0.004,0.003,0.003,5e-4,0\n");
  write("thrown.yaml", R"(kind: dem
time: {dt: 2.5e-6, duration: 2.5e-4}
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4}
particles: {file: thrown.csv}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
  - {name: x_max, point: [0.006, 0, 0], normal: [-1, 0, 0]}
output: {series_interval: 2.5e-6, snapshot_interval: 1.0e-4}
)");
  const CommandResult r = pdamp("run thrown.yaml --out out --quiet --no-plot");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const std::string summary = read_file(dir_ / "out" / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("the state is not finite at step 2 (t = 5e-06 s): particle 0"), std::string::npos)
      << summary;
  EXPECT_NE(r.err.find("the state is not finite"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "particles_00001.vtu")) << "the last state's snapshot";
  const std::string energy = read_file(dir_ / "out" / "energy.csv");
  EXPECT_LT(count_lines(energy), 6u) << "the series stops with the run";
}

TEST_F(Cli, BadCaseExitsTwoNamingKeyAndValueAndWritesNothing) {
  const CommandResult r = pdamp("run bad.yaml --out out --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.yaml: powder.friction: -0.1, must be >= 0"), std::string::npos) << r.err;
  EXPECT_EQ(count_lines(r.err), 1u) << "one message, not a trace: " << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out")) << "a refused case must not create its output folder";
}

TEST_F(Cli, MissingCaseFileAndUnknownOptionExitTwo) {
  EXPECT_EQ(pdamp("run no_such.yaml --quiet").exit_code, 2);
  EXPECT_EQ(pdamp("run good.yaml --out out --speed 3").exit_code, 2);
  EXPECT_EQ(pdamp("run good.yaml --out out --threads 0").exit_code, 2);
  EXPECT_EQ(pdamp("").exit_code, 2) << "a subcommand is required";
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(Cli, HelpOfEveryCommandExitsZeroAndListsItsOptions) {
  struct Expected {
    std::string arguments;
    std::vector<std::string> listed;
  };
  const std::vector<Expected> helps = {
      {"--help", {"Usage: pdamp", "--help", "--version", "run", "check", "bench"}},
      {"run --help", {"Usage: pdamp run", "case", "--out", "--threads", "--quiet", "--help"}},
      {"check --help", {"Usage: pdamp check", "case", "--help"}},
      {"bench --help", {"Usage: pdamp bench", "--help", "dem"}},
  };
  for (const Expected& help : helps) {
    const CommandResult r = pdamp(help.arguments);
    EXPECT_EQ(r.exit_code, 0) << help.arguments << "\n" << r.err;
    for (const std::string& option : help.listed) {
      EXPECT_NE(r.out.find(option), std::string::npos)
          << "pdamp " << help.arguments << " lacks " << option << ":\n"
          << r.out;
    }
  }
}

TEST_F(Cli, CheckAcceptsGoodCaseAndRejectsBadOneWithoutWriting) {
  const CommandResult good = pdamp("check good.yaml");
  EXPECT_EQ(good.exit_code, 0) << good.err;
  EXPECT_NE(good.out.find("good.yaml: valid powder case, 50 particles, 5 walls, 1000 steps"),
            std::string::npos)
      << good.out;
  const CommandResult bad = pdamp("check bad.yaml");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.yaml: powder.friction: -0.1, must be >= 0"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "results")) << "check must not write results";
}

TEST_F(Cli, EnergySeriesIsBitIdenticalForOneAndTwoThreads) {
  const CommandResult one = pdamp("run good.yaml --out one --quiet --threads 1");
  const CommandResult two = pdamp("run good.yaml --out two --quiet --threads 2");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const std::string energy_one = read_file(dir_ / "one" / "energy.csv");
  ASSERT_GT(count_lines(energy_one), 100u);
  EXPECT_TRUE(energy_one == read_file(dir_ / "two" / "energy.csv"))
      << "energy.csv differs between 1 and 2 threads";
  EXPECT_TRUE(read_file(dir_ / "one" / "walls.csv") == read_file(dir_ / "two" / "walls.csv"))
      << "walls.csv differs between 1 and 2 threads";
  EXPECT_TRUE(read_file(dir_ / "one" / "trajectories.csv") == read_file(dir_ / "two" / "trajectories.csv"))
      << "trajectories.csv differs between 1 and 2 threads";
  // The snapshots carry every position and velocity in binary at full precision: the strictest comparison.
  std::size_t n_vtu = 0;
  for (const auto& entry : fs::directory_iterator(dir_ / "one")) {
    if (entry.path().extension() != ".vtu") continue;
    ++n_vtu;
    const fs::path twin = dir_ / "two" / entry.path().filename();
    ASSERT_TRUE(fs::exists(twin)) << twin;
    EXPECT_TRUE(read_file(entry.path()) == read_file(twin)) << entry.path().filename() << " differs";
  }
  EXPECT_GE(n_vtu, 2u);
  EXPECT_NE(read_file(dir_ / "two" / "config.resolved.yaml").find("threads: 2"), std::string::npos);
}

}  // namespace
