// The life of a run called as a library, without a command line (runs/run_life.hpp; shared/STYLE.md's thin
// drivers): the folder claimed and its record written, an earlier run refused unless forced (and then only
// pdamp's files removed), and a run stopped at a step that goes on from its checkpoint to the uninterrupted
// run's end, byte for byte.
#include "runs/run_life.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../io/scratch_folder.hpp"

namespace {

namespace fs = std::filesystem;
using pdamp::Communicator;
using pdamp::runs::RunOptions;

// 200 particles fall onto a floor in a box and collide (list builds, wall contacts, adhesion and rolling
// resistance crossing the checkpoint), 600 steps.
const char* kPowder = R"(kind: dem
time: {dt: 2.5e-6, duration: 1.5e-3}
gravity: [0, 0, -9.81]
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4, poisson: 0.27,
         surface_energy: 0.085, rolling_friction: 0.1}
particles:
  generate:
    distribution: {d50: 1.0e-3, sigma: 0.2707, r_min: 0.353414e-3, r_max: 0.707385e-3}
    arrangement: random
    count: 200
    region: {min: [0, 0, 0.0005], max: [0.006, 0.006, 0.010]}
    seed: 3
    velocity: [0, 0, -0.5]
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
  - {name: x_min, point: [0, 0, 0], normal: [1, 0, 0]}
  - {name: x_max, point: [0.006, 0, 0], normal: [-1, 0, 0]}
  - {name: y_min, point: [0, 0, 0], normal: [0, 1, 0]}
  - {name: y_max, point: [0, 0.006, 0], normal: [0, -1, 0]}
output: {series_interval: 2.5e-5, checkpoint_interval: 2.5e-4}
)";

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class RunLife : public ScratchFolder {
 protected:
  RunOptions options(const std::string& out) {
    RunOptions o;
    o.case_file = write("powder.yaml", kPowder);
    o.out_dir = (dir_ / out).string();
    o.quiet = true;
    o.plot = false;
    return o;
  }
};

TEST_F(RunLife, ARunWritesItsRecordAndAnEarlierRunIsRefusedUnlessForced) {
  const RunOptions first = options("out");
  ASSERT_EQ(pdamp::runs::run_case(first, Communicator{}), 0);
  const std::string summary = read_file(dir_ / "out/summary.json");
  EXPECT_NE(summary.find("\"status\": \"ok\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"n_steps\": 600"), std::string::npos) << summary;
  EXPECT_TRUE(fs::exists(dir_ / "out/config.resolved.yaml"));
  EXPECT_FALSE(fs::exists(dir_ / "out/checkpoint.bin")) << "a finished run cannot go on: no checkpoint";

  write("out/notes.txt", "the user's own file");
  try {
    pdamp::runs::run_case(first, Communicator{});
    ADD_FAILURE() << "a folder holding a run was taken without --force";
  } catch (const pdamp::Error& e) {
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos) << e.what();
  }
  RunOptions forced = first;
  forced.force = true;
  EXPECT_EQ(pdamp::runs::run_case(forced, Communicator{}), 0);
  EXPECT_EQ(read_file(dir_ / "out/notes.txt"), "the user's own file");
  EXPECT_NE(read_file(dir_ / "out/summary.json").find("\"n_steps\": 600"), std::string::npos);
}

TEST_F(RunLife, AnOutputThatIsAFileIsRefusedBeforeAnythingIsWritten) {
  write("taken", "a file");
  const RunOptions o = options("taken");
  EXPECT_THROW(pdamp::runs::run_case(o, Communicator{}), pdamp::Error);
  EXPECT_EQ(read_file(dir_ / "taken"), "a file");
}

TEST_F(RunLife, AStoppedRunGoesOnFromItsCheckpointToTheUninterruptedEnd) {
  ASSERT_EQ(pdamp::runs::run_case(options("whole"), Communicator{}), 0);
  RunOptions stopped = options("stopped");
  stopped.stop_after_step = 333;
  EXPECT_EQ(pdamp::runs::run_case(stopped, Communicator{}), 128 + 2) << "a stop as on SIGINT";
  const std::string interrupted = read_file(dir_ / "stopped/summary.json");
  EXPECT_NE(interrupted.find("\"status\": \"interrupted\""), std::string::npos) << interrupted;
  ASSERT_TRUE(fs::exists(dir_ / "stopped/checkpoint.bin"));

  RunOptions resume;
  resume.resume_dir = (dir_ / "stopped").string();
  resume.quiet = true;
  resume.plot = false;
  ASSERT_EQ(pdamp::runs::run_case(resume, Communicator{}), 0);
  EXPECT_FALSE(fs::exists(dir_ / "stopped/checkpoint.bin"));
  const std::string whole = read_file(dir_ / "whole/energy.csv");
  ASSERT_FALSE(whole.empty());
  EXPECT_EQ(read_file(dir_ / "stopped/energy.csv"), whole);
}

TEST(RunLifeFiles, ForceRemovesWhatARunWritesAndNothingElse) {
  for (const char* name : {"summary.json", "config.resolved.yaml", "checkpoint.bin", "checkpoint_r3.bin.new",
                           "energy.csv", "decay.png", "particles_12.vtu", "particles_4_r1.vtu", "damper.pvd"})
    EXPECT_TRUE(pdamp::runs::written_by_a_run(name)) << name;
  for (const char* name : {"notes.txt", "summary.json.bak", "my_energy.csv", "particles.csv", "case.yaml"})
    EXPECT_FALSE(pdamp::runs::written_by_a_run(name)) << name;
}

}  // namespace
