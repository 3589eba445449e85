// `pdamp run` of a damper (kind: damper) end to end on a small filled beam: the output folder is complete
// (monitor, coupling and energy series, one ParaView collection holding particles and mesh at the same times,
// a summary with the coupling statistics), the coupled energy balance closes, and bad input is refused with
// the key and value.
#include <cstdio>
#include <sstream>
#include <string>

#include "cli_support.hpp"

namespace {

using namespace pdamp::testing_cli;

class DamperCli : public ScratchTest {};

TEST_F(DamperCli, RunWritesACompleteCoupledOutputFolder) {
  write("damper.yaml", kSmallDamper);
  const CommandResult r = pdamp("run damper.yaml --out out --quiet --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The summary, read by Python's json: status, counts, coupling statistics, and the coupled balance.
  write("check.py", R"(import json, sys, csv
s = json.load(open("out/summary.json"))
assert s["status"] == "ok", s
assert s["n_particles"] == 256, s["n_particles"]
assert 1.0 <= s["coupling_iterations_mean"] <= 3.0, s["coupling_iterations_mean"]
assert s["coupling_iterations_max"] >= 1 and s["coupling_steps_at_cap"] == 0
assert abs(s["tip_release_m"]) > 1e-8, s["tip_release_m"]
assert s["peak_rss_mb"] > 0
# The split of the wall time: set-up, the coupled step's parts and the output, none larger than the whole.
c = s["coupling"]
parts = c["particle_s"] + c["face_s"] + c["structure_s"] + c["restore_s"]
assert s["output_s"] > 0 and s["setup_s"] > 0, (s["output_s"], s["setup_s"])
assert s["setup_s"] + parts + s["output_s"] <= 1.01 * s["wall_s"], (s["setup_s"], parts, s["output_s"], s["wall_s"])
rows = list(csv.DictReader(open("out/energy.csv")))
last = rows[-1]
moved = abs(float(last["interface_work_on_particles"]))
assert moved > 0, moved
assert abs(float(last["total_closure"])) < 1e-2 * moved, (last["total_closure"], moved)
monitor = list(csv.reader(open("out/monitor.csv")))
assert monitor[0] == ["t", "ux", "uy", "uz"], monitor[0]
assert len(monitor) == 1 + 201, len(monitor)
coupling = list(csv.DictReader(open("out/coupling.csv")))
assert len(coupling) == 201 and all(int(float(c["iterations"])) >= 1 for c in coupling[1:])
print("ok")
)");
  const CommandResult check = shell(python() + " check.py");
  EXPECT_EQ(check.exit_code, 0) << check.err << read_file(dir_ / "out/summary.json");
  // One collection: particles (part 0) and mesh (part 1) at every snapshot time, each readable by meshio.
  const CommandResult pvd = shell(
      python() + " " + quoted(std::string(PDAMP_SOURCE_DIR) + "/tests/app/check_vtu.py") + " out/damper.pvd");
  ASSERT_EQ(pvd.exit_code, 0) << pvd.err;
  std::istringstream lines(pvd.out);
  std::string word, file;
  double time = 0.0;
  int part = 0, points = 0, particles_sets = 0, mesh_sets = 0;
  while (lines >> word >> time >> part >> file >> points) {
    ASSERT_EQ(word, "dataset");
    if (part == 0) {
      ++particles_sets;
      EXPECT_EQ(points, 256) << file;
    } else {
      ++mesh_sets;
      EXPECT_EQ(points, 7 * 7 * 21 - 3 * 3 * 15) << file;  // no nodes inside the cavity
    }
  }
  EXPECT_EQ(particles_sets, 3);
  EXPECT_EQ(mesh_sets, 3);

  // scripts/powder_column.py: the grid of 16 layers of 1 mm spheres fills the cavity from floor to lid at the
  // start, so both gaps are zero to the grid's round-off, and one line per particle snapshot.
  const CommandResult column =
      shell(python() + " " + quoted(std::string(PDAMP_SOURCE_DIR) + "/scripts/powder_column.py") +
            " out --cavity 0.002 0.018");
  ASSERT_EQ(column.exit_code, 0) << column.err;
  std::istringstream rows(column.out);
  std::string header, first;
  std::getline(rows, header);
  EXPECT_EQ(header, "t,bottom,top,gap_floor,gap_lid");
  std::getline(rows, first);
  double t0 = 1.0, bottom = 0.0, top = 0.0, gap_floor = 1.0, gap_lid = 1.0;
  ASSERT_EQ(std::sscanf(first.c_str(), "%lf,%lf,%lf,%lf,%lf", &t0, &bottom, &top, &gap_floor, &gap_lid), 5)
      << first;
  EXPECT_EQ(t0, 0.0);
  EXPECT_NEAR(gap_floor, 0.0, 1e-9);
  EXPECT_NEAR(gap_lid, 0.0, 1e-9);
  int n_rows = 1;
  for (std::string line; std::getline(rows, line);) n_rows += !line.empty();
  EXPECT_EQ(n_rows, 3);
}

TEST_F(DamperCli, BadInputIsRefusedWithTheKeyAndValue) {
  struct BadCase {
    std::string from, to, expected;
  };
  const BadCase cases[] = {
      {"min: [0.001, 0.001, 0.002], max: [0.005, 0.005, 0.018]",
       "min: [0.001, 0.001, 0.002], max: [0.005, 0.005, 0.0195]", "beyond the cavity"},
      {"kind: damper", "kind: damper\ninterface: walls", "interface: 'walls' is not a face set of the mesh"},
      {"kind: damper", "kind: damper\norientation: upright\ngravity: [0, 0, -9.81]",
       "gravity: give either orientation or gravity"},
      {"kind: damper", "kind: damper\norientation: sideways", "orientation"},
      {"time: {dt: 2.5e-6", "time: {dt: 2.5e-4", "time.dt"},
      {"powder: {density: 8000,", "coupling: {tolerance: -1}\npowder: {density: 8000,",
       "coupling.tolerance: -1"},
      {"powder: {density: 8000,", "coupling: {relaxation: magic}\npowder: {density: 8000,",
       "coupling.relaxation"},
  };
  for (const BadCase& c : cases) {
    write("bad.yaml", replaced(kSmallDamper, c.from, c.to));
    const CommandResult r = pdamp("run bad.yaml --out bad_out --quiet");
    EXPECT_EQ(r.exit_code, 2) << c.to;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << "expected '" << c.expected << "' in: " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "bad_out" / "summary.json"));
  }
}

}  // namespace
