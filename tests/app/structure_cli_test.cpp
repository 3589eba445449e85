// `pdamp run` and `pdamp modes` on a structure-only case, end to end through YAML: the output folder is
// complete, and the frequency of the free vibration in monitor.csv agrees with the modes the solver prints.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <vector>
#include "cli_support.hpp"

namespace {

using namespace pdamp::testing_cli;

namespace fs = std::filesystem;

// A solid steel cantilever 4 x 4 x 40 mm, h = 2 mm: pushed sideways for 0.5 ms, released, then free.
const std::string kCase = R"(kind: structure
time: {dt: 2.5e-6, duration: 3.5e-3, rho_inf: 0.8}
mesh:
  box: {size: [0.004, 0.004, 0.040], element_size: 0.002}
material: {density: 8000, youngs_modulus: 175.0e9, poisson: 0.27}
clamp: [{node_set: clamp}]
loads:
  - {face_set: load, pressure: 1.0e5, curve: [[0, 0], [4.0e-4, 1], [5.0e-4, 1], [5.0e-4, 0]]}
monitor: monitor
output: {snapshot_interval: 1.0e-3}
)";

std::string read_file(const fs::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

class StructureCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pdamp_structure_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "beam.yaml") << kCase;
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(StructureCli, FreeVibrationInMonitorMatchesModesAndOutputIsComplete) {
  const fs::path out = dir_ / "out";
  const MergedCommand ran =
      run_merged("run " + (dir_ / "beam.yaml").string() + " --out " + out.string() + " --quiet");
  ASSERT_EQ(ran.status, 0) << ran.output;
  for (const char* file :
       {"config.resolved.yaml", "summary.json", "monitor.csv", "energy.csv", "mesh.pvd", "mesh_00000.vtu"}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
  EXPECT_NE(read_file(out / "summary.json").find("\"status\": \"ok\""), std::string::npos);
  EXPECT_NE(read_file(out / "summary.json").find("\"peak_rss_mb\": "), std::string::npos);
  EXPECT_NE(read_file(out / "mesh_00000.vtu").find("Name=\"displacement\""), std::string::npos);

  // monitor.csv: a header and one row per step (1400 steps plus the initial state).
  std::ifstream monitor(out / "monitor.csv");
  std::string line;
  std::getline(monitor, line);
  EXPECT_EQ(line, "t,ux,uy,uz");
  std::vector<double> t, ux;
  while (std::getline(monitor, line)) {
    std::stringstream row(line);
    double values[4];
    char comma;
    row >> values[0] >> comma >> values[1] >> comma >> values[2] >> comma >> values[3];
    t.push_back(values[0]);
    ux.push_back(values[1]);
  }
  ASSERT_EQ(t.size(), 1401u);

  // Frequency from the zero crossings of u_x after the release (the static offset is zero without gravity).
  std::vector<double> crossings;
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (t[k - 1] < 6.0e-4) continue;
    if ((ux[k - 1] < 0.0) != (ux[k] < 0.0)) {
      crossings.push_back(t[k - 1] + (t[k] - t[k - 1]) * ux[k - 1] / (ux[k - 1] - ux[k]));
    }
  }
  ASSERT_GE(crossings.size(), 7u);
  const double measured = 0.5 * (crossings.size() - 1) / (crossings.back() - crossings.front());

  const MergedCommand modes = run_merged("modes " + (dir_ / "beam.yaml").string() + " --count 2");
  ASSERT_EQ(modes.status, 0) << modes.output;
  const std::size_t at = modes.output.find("\n1,");
  ASSERT_NE(at, std::string::npos) << modes.output;
  const double first = std::stod(modes.output.substr(at + 3));
  EXPECT_NEAR(measured, first, 5e-3 * first) << modes.output;
}

TEST_F(StructureCli, UnknownFaceSetIsRefusedWithTheAvailableSets) {
  std::string text = kCase;
  text.replace(text.find("face_set: load"), 14, "face_set: side");
  std::ofstream(dir_ / "bad.yaml") << text;
  const MergedCommand ran =
      run_merged("run " + (dir_ / "bad.yaml").string() + " --out " + (dir_ / "bad_out").string());
  EXPECT_EQ(ran.status, 2);
  EXPECT_NE(ran.output.find("loads[0].face_set: 'side' is not a face set of the mesh; available:"),
            std::string::npos)
      << ran.output;
  EXPECT_FALSE(fs::exists(dir_ / "bad_out"));
}

}  // namespace
