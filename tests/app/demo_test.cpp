// The quick demo of `make run` (examples/demo_damper.yaml) completes end to end: a packing prepared at the
// target density, the coupled run, the damping analysis and the decay plot.
#include <string>

#include "cli_support.hpp"

namespace {

using namespace pdamp::testing_cli;

class Demo : public ScratchTest {};

TEST_F(Demo, QuickDemoRunsThePipelineToDampingRatiosAndAPlot) {
  const std::string demo = std::string(PDAMP_SOURCE_DIR) + "/examples/demo_damper.yaml";
  const CommandResult r = shell("PDAMP_PACKING_CACHE=" + quoted((dir_ / "packings").string()) + " " +
                                quoted(PDAMP_BINARY) + " run " + quoted(demo) + " --out out </dev/null");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("zeta_1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("decay plot"), std::string::npos) << r.out;
  write("check.py", R"(import json, math, os
s = json.load(open("out/summary.json"))
assert s["status"] == "ok", s
assert abs(s["phi"] - 0.58) <= 1e-3, s["phi"]
assert s["n_particles"] > 1000, s["n_particles"]
for key in ("zeta_1", "zeta_2", "zeta_bar_5"):
    assert s[key] is not None and 0.0 < s[key] < 0.5, (key, s[key])
assert 400.0 < s["frequency_hz"] < 1000.0, s["frequency_hz"]
assert 1.0 <= s["coupling_iterations_mean"] < 1.5, s["coupling_iterations_mean"]
assert s["coupling_steps_at_cap"] == 0
assert 1e-5 < abs(s["tip_release_m"]) < 1e-4, s["tip_release_m"]
assert os.path.getsize("out/decay.png") > 10000 or not os.path.exists("/usr/lib/python3/dist-packages/matplotlib")
print("ok")
)");
  const CommandResult check = shell(python() + " check.py");
  EXPECT_EQ(check.exit_code, 0) << check.err << read_file(dir_ / "out/summary.json");
}

}  // namespace
