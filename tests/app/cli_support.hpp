#pragma once
// Shared pieces of the command-line tests: a scratch folder per test, and running the real binary
// (PDAMP_BINARY) or a shell command in it with stdout, stderr and the exit code captured.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace pdamp::testing_cli {

namespace fs = std::filesystem;

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline std::string quoted(const std::string& text) {
  return "'" + text + "'";
}

/// Debian's interpreter carries python3-meshio (scripts/setup.sh); a python3 first on PATH may not.
inline std::string python() {
  return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
}

/// Runs the binary with `arguments` from the current folder, stdout and stderr merged.
struct MergedCommand {
  int status = -1;
  std::string output;
};
inline MergedCommand run_merged(const std::string& arguments) {
  MergedCommand result;
  const std::string command = std::string(PDAMP_BINARY) + " " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  char buffer[4096];
  while (pipe && fgets(buffer, sizeof buffer, pipe)) result.output += buffer;
  const int status = pipe ? pclose(pipe) : -1;
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

/// `text` with the first `from` replaced by `to`; a test fails when `from` is not there.
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// A 6 x 6 x 20 mm beam with a 4 x 4 x 16 mm cavity holding 4 x 4 x 16 particles of 1 mm on a grid, loaded
// sideways (ramp 0.2 ms, release at 0.25 ms), 0.5 ms in all.
inline const std::string kSmallDamper = R"(kind: damper
time: {dt: 2.5e-6, duration: 5.0e-4}
mesh:
  box:
    size: [0.006, 0.006, 0.020]
    element_size: 0.001
    cavities:
      - {min: [0.001, 0.001, 0.002], size: [0.004, 0.004, 0.016]}
loads:
  - face_set: load
    pressure: 2.0e5
    curve: [[0, 0], [2.0e-4, 1], [2.5e-4, 1], [2.5e-4, 0]]
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4}
packing:
  generate:
    distribution: {d50: 1.0e-3}
    arrangement: grid
    region: {min: [0.001, 0.001, 0.002], max: [0.005, 0.005, 0.018]}
output: {snapshot_interval: 2.5e-4, series_interval: 2.5e-5}
)";

/// A fixture with a fresh scratch folder named after the test, kept when the test fails.
class ScratchTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("pdamp_" + std::string(testing::UnitTest::GetInstance()->current_test_info()->test_suite_name()) +
            "_" + testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // Each test's own packing cache: nothing is read from, or left in, the user's (docs/workflow.md).
    setenv("PDAMP_PACKING_CACHE", (dir_ / ".packing_cache").c_str(), 1);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  void write(const std::string& name, const std::string& text) const { std::ofstream(dir_ / name) << text; }

  CommandResult shell(const std::string& command) const {
    const fs::path out = dir_ / ".stdout", err = dir_ / ".stderr";
    const std::string line = "cd " + quoted(dir_.string()) + " && " + command + " >" + quoted(out.string()) +
                             " 2>" + quoted(err.string());
    const int status = std::system(line.c_str());
    CommandResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_file(out);
    r.err = read_file(err);
    fs::remove(out);
    fs::remove(err);
    return r;
  }
  CommandResult pdamp(const std::string& arguments) const {
    return shell(quoted(PDAMP_BINARY) + " " + arguments + " </dev/null");
  }

  fs::path dir_;
};

}  // namespace pdamp::testing_cli
