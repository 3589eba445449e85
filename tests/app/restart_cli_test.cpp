// Checkpoints, interruption and `pdamp run --resume` end to end (docs/reliability.md, "Restart and
// interruption"): a run stopped at an arbitrary step, by the fault-injection switch or by a real SIGTERM,
// goes on from its checkpoint and writes every output file byte for byte as the uninterrupted run does, for
// powder, structure and coupled damper cases (single- and multi-rate, with adhesion and rolling resistance,
// so that every kind of contact history crosses the checkpoint). Checkpoints that do not belong to the case,
// or that are damaged, are refused with a message naming the cause.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_support.hpp"
#include "core/hash.hpp"

namespace {

using namespace pdamp::testing_cli;

// The damper of DamperCli, 200 steps, with a checkpoint every 40.
const std::string kDamper = [] {
  std::string text = kSmallDamper;
  const std::string output = "series_interval: 2.5e-5}";
  return text.replace(text.find(output), output.size(),
                      "series_interval: 2.5e-5, checkpoint_interval: 1.0e-4}");
}();

// 300 particles fall onto a floor in a box and collide (list builds, sorting, wall contacts), 2,000 steps.
const std::string kPowder = R"(kind: dem
time: {dt: 2.5e-6, duration: 5.0e-3}
gravity: [0, 0, -9.81]
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4, poisson: 0.27,
         surface_energy: 0.085, rolling_friction: 0.1}
particles:
  generate:
    distribution: {d50: 1.0e-3, sigma: 0.2707, r_min: 0.353414e-3, r_max: 0.707385e-3}
    arrangement: random
    count: 300
    region: {min: [0, 0, 0.0005], max: [0.006, 0.006, 0.012]}
    seed: 3
    velocity: [0, 0, -0.5]
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
  - {name: x_min, point: [0, 0, 0], normal: [1, 0, 0]}
  - {name: x_max, point: [0.006, 0, 0], normal: [-1, 0, 0]}
  - {name: y_min, point: [0, 0, 0], normal: [0, 1, 0]}
  - {name: y_max, point: [0, 0.006, 0], normal: [0, -1, 0]}
output: {series_interval: 2.5e-5, snapshot_interval: 1.0e-3, trace: [0, 150]}
)";

// The solid cantilever of StructureCli, 4 x 4 x 40 mm at h = 2 mm, pushed and released, 400 steps.
const std::string kStructure = R"(kind: structure
time: {dt: 2.5e-6, duration: 1.0e-3, rho_inf: 0.8}
mesh:
  box: {size: [0.004, 0.004, 0.040], element_size: 0.002}
material: {density: 8000, youngs_modulus: 175.0e9, poisson: 0.27}
clamp: [{node_set: clamp}]
loads:
  - {face_set: load, pressure: 1.0e5, curve: [[0, 0], [4.0e-4, 1], [5.0e-4, 1], [5.0e-4, 0]]}
monitor: monitor
output: {snapshot_interval: 2.5e-4}
)";

/// The text without its `threads:` line (when `drop`).
std::string without_threads(std::string text, bool drop) {
  if (!drop) return text;
  const auto at = text.find("\nthreads:");
  if (at != std::string::npos) text.erase(at, text.find('\n', at + 1) - at);
  return text;
}

/// A study table without its wall_s column.
std::string without_wall_times(const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  std::size_t column = std::string::npos;
  std::string out, line;
  std::istringstream in(csv);
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream fields(line);
    while (std::getline(fields, cell, ',')) cells.push_back(cell);
    if (column == std::string::npos)
      column = static_cast<std::size_t>(std::find(cells.begin(), cells.end(), "wall_s") - cells.begin());
    if (column < cells.size()) cells.erase(cells.begin() + static_cast<std::ptrdiff_t>(column));
    for (const std::string& c : cells) out += c + ",";
    out += "\n";
  }
  return out;
}

class Restart : public ScratchTest {
 protected:
  /// Every file of `reference` but summary.json (wall times) is in `resumed` with the same bytes, and no
  /// other.
  void expect_same_outputs(const std::string& reference, const std::string& resumed) const {
    std::size_t compared = 0;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir_ / reference)) {
      const std::string name = entry.path().filename().string();
      if (name == "summary.json") continue;
      ASSERT_TRUE(fs::exists(dir_ / resumed / name)) << name << " is missing after the resume";
      // The record names the threads, which a resume may change.
      const bool record = name == "config.resolved.yaml";
      EXPECT_TRUE(without_threads(read_file(entry.path()), record) ==
                  without_threads(read_file(dir_ / resumed / name), record))
          << name << " differs between the uninterrupted and the resumed run";
      ++compared;
    }
    EXPECT_GE(compared, 5u);
    for (const fs::directory_entry& entry : fs::directory_iterator(dir_ / resumed)) {
      const std::string name = entry.path().filename().string();
      EXPECT_TRUE(fs::exists(dir_ / reference / name)) << name << " is left over in the resumed folder";
    }
  }
  /// Runs `case_file` whole into `full`; then into `part` stopped after `stop_step`, and resumed.
  void interrupt_and_resume(const std::string& case_file, int stop_step, const std::string& threads = "1") {
    const CommandResult full =
        pdamp("run " + case_file + " --out full --quiet --no-plot --threads " + threads);
    ASSERT_EQ(full.exit_code, 0) << full.err;
    const CommandResult part = pdamp("run " + case_file + " --out part --quiet --no-plot --threads " +
                                     threads + " --stop-after-step " + std::to_string(stop_step));
    ASSERT_EQ(part.exit_code, 130) << part.err;
    const std::string summary = read_file(dir_ / "part/summary.json");
    EXPECT_NE(summary.find("\"status\": \"interrupted\""), std::string::npos) << summary;
    EXPECT_NE(summary.find("pdamp run --resume part"), std::string::npos) << summary;
    EXPECT_NE(part.err.find("stopped by SIGINT after step " + std::to_string(stop_step)), std::string::npos)
        << part.err;
    ASSERT_TRUE(fs::exists(dir_ / "part/checkpoint.bin"));
    // A resume may use other threads: the powder's results do not depend on them.
    const CommandResult resumed = pdamp("run --resume part --quiet --no-plot --threads 2");
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    EXPECT_FALSE(fs::exists(dir_ / "part/checkpoint.bin")) << "a finished run keeps no checkpoint";
    const std::string done = read_file(dir_ / "part/summary.json");
    EXPECT_NE(done.find("\"status\": \"ok\""), std::string::npos) << done;
    EXPECT_NE(done.find("\"resumed_from_step\": " + std::to_string(stop_step)), std::string::npos) << done;
    expect_same_outputs("full", "part");
  }
};

TEST_F(Restart, DamperGoesOnBitForBitFromAnArbitraryStep) {
  write("damper.yaml", kDamper);
  interrupt_and_resume("damper.yaml", 77);
}

TEST_F(Restart, MultiRateDamperWithAdhesionAndRollingGoesOnBitForBit) {
  std::string text =
      replaced(kDamper, "friction: 0.4}", "friction: 0.4, surface_energy: 0.085, rolling_friction: 0.1}");
  text += "coupling: {substeps: 2}\n";
  write("damper.yaml", text);
  interrupt_and_resume("damper.yaml", 53);
}

TEST_F(Restart, PowderGoesOnBitForBitFromAnArbitraryStep) {
  write("powder.yaml", kPowder);
  interrupt_and_resume("powder.yaml", 1237);
}

TEST_F(Restart, StructureGoesOnBitForBitFromAnArbitraryStep) {
  write("beam.yaml", kStructure);
  interrupt_and_resume("beam.yaml", 151, "2");
}

// A real SIGTERM at whatever step the run has reached: exit 143, summary "interrupted", and the resumed run
// equals the uninterrupted one.
TEST_F(Restart, SigtermStopsWithACheckpointAndTheRunGoesOn) {
  write("damper.yaml", replaced(kDamper, "duration: 5.0e-4", "duration: 2.0e-3"));
  const CommandResult full = pdamp("run damper.yaml --out full --quiet --no-plot --threads 1");
  ASSERT_EQ(full.exit_code, 0) << full.err;
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::chdir(dir_.c_str());
    ::execl(PDAMP_BINARY, PDAMP_BINARY, "run", "damper.yaml", "--out", "part", "--quiet", "--no-plot",
            "--threads", "1", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait until the run has taken some steps (its monitor has rows), then stop it.
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    const std::string monitor = read_file(dir_ / "part/monitor.csv");
    if (std::count(monitor.begin(), monitor.end(), '\n') > 40) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(child, SIGTERM);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  const int code = WEXITSTATUS(status);
  if (code == 0) GTEST_SKIP() << "the run finished before the signal arrived";
  ASSERT_EQ(code, 143);
  const std::string summary = read_file(dir_ / "part/summary.json");
  EXPECT_NE(summary.find("\"status\": \"interrupted\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("stopped by SIGTERM"), std::string::npos) << summary;
  const CommandResult resumed = pdamp("run --resume part --quiet --no-plot --threads 1");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  expect_same_outputs("full", "part");
}

// A packing preparation (rain deposition with adhesion and rolling resistance, its own deposition stiffness,
// two targets taken from the same check of the compressed bed), 336 particles, about 119,000 steps in all:
// rain and settling to 72,000, the bed's compression to 72,050, the first packing's closing to about 72,600
// and its rest to 92,650, the second packing's to about 118,850.
const std::string kPreparation = R"(kind: packing
packing_density: [0.51, 0.53]
threads: 1
cavity: {size: [0.010, 0.010, 0.020]}
preparation: {deposition: rain, surface_energy: 0.34, rolling_friction: 0.1, stiffness: 11284,
              compression: {friction: 0.1}, closing_strain: 0.15, tolerance: 0.004}
powder:
  stiffness: 22568
  distribution: {d50: 2.0e-3}
)";

// Stopped in each phase (during the rain, while the first packing's plate closes its box, during its rest,
// during the second packing's rest with the first one's file written) and resumed, a preparation writes every
// packing file and compression.csv byte for byte as the uninterrupted one, also on other threads.
TEST_F(Restart, PreparationGoesOnBitForBitFromEveryPhase) {
  write("prepare.yaml", kPreparation);
  const CommandResult full = pdamp("prepare prepare.yaml --out full --quiet --no-plot");
  ASSERT_EQ(full.exit_code, 0) << full.err;
  const std::vector<std::string> files = {"packing_phi0.510.csv", "packing_phi0.530.csv", "compression.csv"};
  for (const std::string& name : files) ASSERT_TRUE(fs::exists(dir_ / "full" / name)) << name;
  for (const int stop : {30000, 72120, 85000, 110000}) {
    SCOPED_TRACE("stopped after step " + std::to_string(stop));
    const std::string out = "part" + std::to_string(stop);
    const CommandResult part = pdamp("prepare prepare.yaml --out " + out +
                                     " --quiet --no-plot --stop-after-step " + std::to_string(stop));
    ASSERT_EQ(part.exit_code, 130) << part.err;
    const std::string summary = read_file(dir_ / out / "summary.json");
    EXPECT_NE(summary.find("\"status\": \"interrupted\""), std::string::npos) << summary;
    EXPECT_NE(summary.find("pdamp prepare prepare.yaml --out " + out + " --resume"), std::string::npos)
        << summary;
    ASSERT_TRUE(fs::exists(dir_ / out / "checkpoint.bin"));
    // The checkpoint comes at the first step after the request at which no phase checks anything.
    const std::string key = "\"checkpoint_step\": ";
    ASSERT_NE(summary.find(key), std::string::npos) << summary;
    const long at = std::stol(summary.substr(summary.find(key) + key.size()));
    EXPECT_GT(at, stop);
    EXPECT_LE(at, stop + 100);
    EXPECT_EQ(fs::exists(dir_ / out / files[0]), stop > 92650) << "the first packing is written at its rest";
    const std::string threads = stop == 85000 ? " --threads 2" : "";
    const CommandResult resumed =
        pdamp("prepare prepare.yaml --out " + out + " --quiet --no-plot --resume" + threads);
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    EXPECT_FALSE(fs::exists(dir_ / out / "checkpoint.bin")) << "a finished preparation keeps no checkpoint";
    const std::string done = read_file(dir_ / out / "summary.json");
    EXPECT_NE(done.find("\"status\": \"ok\""), std::string::npos) << done;
    EXPECT_NE(done.find("\"resumed_from_step\": " + std::to_string(at)), std::string::npos) << done;
    for (const std::string& name : files) {
      EXPECT_TRUE(read_file(dir_ / "full" / name) == read_file(dir_ / out / name))
          << name << " differs between the uninterrupted and the resumed preparation";
    }
  }
}

// A preparation's checkpoint is not overwritten by a new start, not read for another case, and a resume
// without one says so.
TEST_F(Restart, PreparationCheckpointsAreKeptAndRefusedForAnotherCase) {
  write("prepare.yaml", kPreparation);
  ASSERT_EQ(pdamp("prepare prepare.yaml --out part --quiet --no-plot --stop-after-step 2000").exit_code, 130);
  const std::string checkpoint = read_file(dir_ / "part/checkpoint.bin");
  const CommandResult again = pdamp("prepare prepare.yaml --out part --quiet --no-plot");
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("part/checkpoint.bin holds an interrupted preparation: go on with pdamp prepare "
                           "prepare.yaml --out part --resume, or delete it to start over"),
            std::string::npos)
      << again.err;
  EXPECT_TRUE(read_file(dir_ / "part/checkpoint.bin") == checkpoint) << "the checkpoint was touched";
  write("other.yaml", replaced(kPreparation, "friction: 0.1}", "friction: 0.12}"));
  const CommandResult other = pdamp("prepare other.yaml --out part --quiet --no-plot --resume");
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("written for another case"), std::string::npos) << other.err;
  const CommandResult none = pdamp("prepare prepare.yaml --out elsewhere --quiet --no-plot --resume");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("--resume: no checkpoint elsewhere/checkpoint.bin to go on from"),
            std::string::npos)
      << none.err;
}

// A kill -9 while a checkpoint is being written leaves checkpoint.bin.tmp beside the previous checkpoint: the
// resume reads the previous one. A damaged checkpoint, one of another case or of another pdamp is refused.
TEST_F(Restart, DamagedOrForeignCheckpointsAreRefusedWithTheCause) {
  write("damper.yaml", kDamper);
  ASSERT_EQ(pdamp("run damper.yaml --out full --quiet --no-plot --threads 1").exit_code, 0);
  ASSERT_EQ(pdamp("run damper.yaml --out part --quiet --no-plot --threads 1 --stop-after-step 120").exit_code,
            130);
  const std::string good = read_file(dir_ / "part/checkpoint.bin");
  ASSERT_GT(good.size(), 1000u);
  auto put = [&](const std::string& bytes) {
    std::ofstream(dir_ / "part/checkpoint.bin", std::ios::binary) << bytes;
  };
  auto resume_error = [&] {
    const CommandResult r = pdamp("run --resume part --quiet --no-plot --threads 1");
    EXPECT_NE(r.exit_code, 0);
    return r.err;
  };
  // Truncated, or altered by a byte: the checksum tells, before any state is read.
  put(good.substr(0, good.size() / 2));
  EXPECT_NE(resume_error().find("damaged: its checksum does not match"), std::string::npos);
  {
    std::string other = good;
    other[other.size() / 3] ^= 0x10;
    put(other);
    EXPECT_NE(resume_error().find("damaged: its checksum does not match"), std::string::npos);
  }
  // Not a checkpoint.
  put("kind: damper\n");
  EXPECT_NE(resume_error().find("not a pdamp checkpoint"), std::string::npos);
  // Written by another version of pdamp (the engine string differs), or for another case (the pressure in the
  // case text it keeps): both with a valid checksum, as that pdamp or that case would write them.
  auto resealed = [&](std::string bytes) {
    const std::uint64_t checksum = pdamp::Fnv1a().add(bytes.data(), bytes.size() - 8).value();
    std::memcpy(bytes.data() + bytes.size() - 8, &checksum, 8);
    return bytes;
  };
  {
    std::string other = good;
    const auto at = other.find(PDAMP_VERSION);
    ASSERT_NE(at, std::string::npos);
    other[at] = other[at] == '9' ? '8' : '9';
    put(resealed(other));
    EXPECT_NE(resume_error().find("finish the run with the pdamp that wrote it"), std::string::npos);
  }
  {
    std::string other = good;
    const auto at = other.find("pressure: 2.0e5");
    ASSERT_NE(at, std::string::npos);
    other.replace(at, 15, "pressure: 3.0e5");
    put(resealed(other));
    EXPECT_NE(resume_error().find("written for another case"), std::string::npos);
  }
  // The previous checkpoint beside a half-written one: the resume goes on from the previous one.
  put(good);
  std::ofstream(dir_ / "part/checkpoint.bin.tmp", std::ios::binary) << good.substr(0, 999);
  ASSERT_EQ(pdamp("run --resume part --quiet --no-plot --threads 1").exit_code, 0);
  fs::remove(dir_ / "part/checkpoint.bin.tmp");
  expect_same_outputs("full", "part");
  // Nothing left to go on with.
  EXPECT_NE(resume_error().find("the run there finished"), std::string::npos);
  EXPECT_NE(pdamp("run --resume nowhere").err.find("no such folder"), std::string::npos);
  EXPECT_NE(pdamp("run damper.yaml --resume part").err.find("give the folder only"), std::string::npos);
}

// A study whose variant was interrupted goes on from that variant's checkpoint when it is run again, and its
// results are those of the uninterrupted study.
TEST_F(Restart, StudyResumesInterruptedVariantsFromTheirCheckpoints) {
  write("damper.yaml", kDamper);
  write("study.yaml", R"(kind: study
base: damper.yaml
vary:
  powder.friction: [0.2, 0.4]
)");
  const CommandResult reference = pdamp("study study.yaml --out reference --jobs 1 --threads 1 --no-plot");
  ASSERT_EQ(reference.exit_code, 0) << reference.err;
  // The same study where the second variant was stopped after step 90.
  ASSERT_EQ(pdamp("study study.yaml --out again --jobs 1 --threads 1 --no-plot").exit_code, 0);
  fs::path variant;
  for (const fs::directory_entry& e : fs::directory_iterator(dir_ / "again/variants"))
    if (e.path().filename().string().find("0.4") != std::string::npos) variant = e.path();
  ASSERT_FALSE(variant.empty());
  const std::string name = variant.filename().string();
  const CommandResult stopped =
      pdamp("run " + (variant / "case.yaml").string() + " --out " + variant.string() +
            " --force --quiet --no-plot --threads 1 --stop-after-step 90");
  ASSERT_EQ(stopped.exit_code, 130) << stopped.err;
  const CommandResult again = pdamp("study study.yaml --out again --jobs 1 --threads 1 --no-plot");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find(name + " goes on from its checkpoint"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("1 going on from checkpoints"), std::string::npos) << again.err;
  for (const char* file : {"monitor.csv", "energy.csv", "coupling.csv"})
    EXPECT_TRUE(read_file(variant / file) == read_file(dir_ / "reference/variants" / name / file)) << file;
  EXPECT_TRUE(without_wall_times(read_file(dir_ / "again/study.csv")) ==
              without_wall_times(read_file(dir_ / "reference/study.csv")))
      << read_file(dir_ / "again/study.csv") << "\n"
      << read_file(dir_ / "reference/study.csv");
}

}  // namespace

namespace {

using namespace pdamp::testing_cli;

// config.resolved.yaml is a valid case that reproduces its run bit for bit (issue 13, item 5), for each kind:
// its file names are absolute (the record lies in another folder than the case), a load's curve holds its
// points (also those read from a curve_file), a damper keeps its orientation and not the gravity it stands
// for, a wall without friction of its own shows none (not the sentinel -1), and `derived` is ignored on
// reading.
class ResolvedRecord : public ScratchTest {
 protected:
  void expect_rerun_identical(const std::string& case_file) {
    const CommandResult first = pdamp("run " + case_file + " --out first --quiet --no-plot --threads 1");
    ASSERT_EQ(first.exit_code, 0) << first.err;
    const std::string record = read_file(dir_ / "first/config.resolved.yaml");
    EXPECT_EQ(record.find(": -1\n"), std::string::npos) << record;
    EXPECT_NE(record.find("derived:"), std::string::npos) << record;
    fs::create_directories(dir_ / "elsewhere");
    const CommandResult again =
        shell("cd elsewhere && " + quoted(PDAMP_BINARY) +
              " run ../first/config.resolved.yaml --out ../again --quiet --no-plot --threads 1");
    ASSERT_EQ(again.exit_code, 0) << again.err << record;
    std::size_t compared = 0;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir_ / "first")) {
      const std::string name = entry.path().filename().string();
      if (name == "summary.json") continue;  // wall times, and the case's name
      EXPECT_TRUE(read_file(entry.path()) == read_file(dir_ / "again" / name)) << name << " differs";
      ++compared;
    }
    EXPECT_GE(compared, 4u);
  }
};

TEST_F(ResolvedRecord, PowderFromAParticleFileRunsAgainBitForBit) {
  fs::create_directories(dir_ / "in");
  write("in/p.csv",
        "id,x,y,z,r\n0,0.001,0.001,0.0012,0.0005\n1,0.0021,0.001,0.003,0.0005\n"
        "2,0.001,0.0022,0.005,0.0006\n3,0.0025,0.0025,0.0013,0.0004\n");
  write("in/powder.yaml", R"(kind: dem
time: {dt: 2.5e-6, duration: 5.0e-3}
gravity: [0, 0, -9.81]
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4}
particles: {file: p.csv}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
  - {name: x_min, point: [0, 0, 0], normal: [1, 0, 0], friction: 0.1}
output: {series_interval: 5.0e-5}
)");
  expect_rerun_identical("in/powder.yaml");
  EXPECT_NE(read_file(dir_ / "first/config.resolved.yaml").find((dir_ / "in/p.csv").string()),
            std::string::npos);
}

TEST_F(ResolvedRecord, StructureWithACurveFileRunsAgainBitForBit) {
  fs::create_directories(dir_ / "in");
  write("in/ramp.csv", "t,factor\n0,0\n4.0e-4,1\n5.0e-4,1\n5.0e-4,0\n");
  write("in/beam.yaml", R"(kind: structure
time: {dt: 2.5e-6, duration: 1.0e-3, rho_inf: 0.8}
mesh:
  box: {size: [0.004, 0.004, 0.040], element_size: 0.002}
material: {density: 8000, youngs_modulus: 175.0e9, poisson: 0.27}
clamp: [{node_set: clamp}]
loads:
  - {face_set: load, pressure: 1.0e5, curve_file: ramp.csv}
monitor: monitor
output: {snapshot_interval: 5.0e-4}
)");
  expect_rerun_identical("in/beam.yaml");
  const std::string record = read_file(dir_ / "first/config.resolved.yaml");
  EXPECT_NE(record.find("- [0.00050000000000000001, 1]"), std::string::npos) << record;
  EXPECT_EQ(record.find("curve_file"), std::string::npos) << record;
}

TEST_F(ResolvedRecord, DamperWithAnOrientationRunsAgainBitForBit) {
  write("damper.yaml", replaced(kDamper, "kind: damper\n", "kind: damper\norientation: horizontal\n"));
  expect_rerun_identical("damper.yaml");
  const std::string record = read_file(dir_ / "first/config.resolved.yaml");
  EXPECT_NE(record.find("orientation: horizontal"), std::string::npos) << record;
}

}  // namespace
