// The quick demo of `make run` (examples/demo_damper.yaml) completes end to end: a packing prepared at the
// target density, the coupled run, the damping analysis and the decay plot.
#include <string>

#include "cli_support.hpp"

namespace {

using namespace pdamp::testing_cli;

class Demo : public ScratchTest {};

// "1" when this build is the one `make run` makes: gcc, no sanitizer.
#if defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
constexpr const char* kMakeRunsCompiler = "1";
#else
constexpr const char* kMakeRunsCompiler = "0";
#endif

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
# The README states the demo's particle count (issue 29, item 11: it said 1,566 of 1,570): the count of the
# build `make run` makes (gcc). Another compiler rounds differently, its rain settles other grains, and its
# count (clang's sanitizer build: 1,573) lies within 0.5 % of the README's.
import re
readme = " ".join(open(os.path.join(os.environ["PDAMP_SOURCE_DIR"], "README.md")).read().split())
stated = re.search(r"([0-9,]+) particles of D50 = 3 mm", readme)
assert stated, "the README states no demo particle count"
stated = int(stated.group(1).replace(",", ""))
if os.environ["PDAMP_EXACT_BUILD"] == "1":
    assert stated == s["n_particles"], (stated, s["n_particles"])
else:
    assert abs(stated - s["n_particles"]) <= 0.005 * stated, (stated, s["n_particles"])
for key in ("zeta_1", "zeta_2", "zeta_bar_5"):
    assert s[key] is not None and 0.0 < s[key] < 0.5, (key, s[key])
assert 400.0 < s["frequency_hz"] < 1000.0, s["frequency_hz"]
assert 1.0 <= s["coupling_iterations_mean"] < 1.5, s["coupling_iterations_mean"]
assert s["coupling_steps_at_cap"] == 0
assert 1e-5 < abs(s["tip_release_m"]) < 1e-4, s["tip_release_m"]
assert os.path.getsize("out/decay.png") > 10000 or not os.path.exists("/usr/lib/python3/dist-packages/matplotlib")
print("ok")
)");
  const CommandResult check = shell("PDAMP_SOURCE_DIR=" + quoted(PDAMP_SOURCE_DIR) +
                                    " PDAMP_EXACT_BUILD=" + kMakeRunsCompiler + " " + python() + " check.py");
  EXPECT_EQ(check.exit_code, 0) << check.err << read_file(dir_ / "out/summary.json");

  // The same run ended once its decay has died (analysis.stop_when_decayed, docs/analysis.md): the demo's
  // decay reaches the noise floor at 16 ms of 30, so the run ends early, on the packing cached above, with
  // the figures of the whole run to the last digit.
  write("stop.yaml",
        replaced(read_file(demo), "output: {", "analysis: {stop_when_decayed: true}\noutput: {"));
  const CommandResult stop = shell("PDAMP_PACKING_CACHE=" + quoted((dir_ / "packings").string()) + " " +
                                   quoted(PDAMP_BINARY) + " run stop.yaml --out stop --no-plot </dev/null");
  ASSERT_EQ(stop.exit_code, 0) << stop.err;
  EXPECT_NE(stop.out.find("the decay died"), std::string::npos) << stop.out;
  write("check_stop.py", R"(import json
full = json.load(open("out/summary.json"))
stop = json.load(open("stop/summary.json"))
assert stop["status"] == "ok" and stop["stopped_when_decayed"] is True, stop
assert not full["stopped_when_decayed"] and full["n_steps"] == 4000, full["n_steps"]
assert 2000 < stop["n_steps"] < 0.8 * full["n_steps"], stop["n_steps"]
assert abs(stop["simulated_time_s"] - stop["n_steps"] * stop["dt_s"]) < 1e-12 and stop["duration_s"] == 0.03
for key in ("zeta_1", "zeta_2", "zeta_bar_5", "frequency_hz"):
    assert stop[key] == full[key], (key, stop[key], full[key])
rows = open("stop/monitor.csv").read().splitlines()
assert len(rows) == 1 + stop["n_steps"] + 1, (len(rows), stop["n_steps"])
print("ok")
)");
  const CommandResult check_stop = shell(python() + " check_stop.py");
  EXPECT_EQ(check_stop.exit_code, 0) << check_stop.err << read_file(dir_ / "stop/summary.json");
}

}  // namespace
