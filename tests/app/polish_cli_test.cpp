// Issue 29's rough edges of the command line, each as a new user met it on c58ff28 (docs/reliability.md, the
// table's rows of issue 29): an --out under a file or in a folder pdamp cannot write in, prepare's --out, a
// folder left by a killed run, check's silence on a coarse structural step, a misspelt key, a YAML file whose
// top level is a list, an unknown command, the help text, and the two packing caches.
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace {

using namespace pdamp::testing_cli;

const std::string kPowder = R"(kind: dem
time: {dt: 2.5e-6, duration: 2.5e-4}
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4}
particles:
  generate:
    distribution: {d50: 1.0e-3, sigma: 0.2707, r_min: 0.353414e-3, r_max: 0.707385e-3}
    arrangement: random
    count: 20
    region: {min: [0, 0, 0.0005], max: [0.006, 0.006, 0.010]}
    seed: 3
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
)";

const std::string kPacking = R"(kind: packing
packing_density: 0.58
powder:
  distribution: {d50: 2.5e-3}
)";

class PolishCli : public ScratchTest {};

// Item 1: each was "pdamp: internal error: filesystem error: ..." with exit 1. /sys stands for a folder one
// cannot write in: root may write in a folder of mode 0555, not there.
TEST_F(PolishCli, AnOutputUnderAFileOrInAFolderPdampCannotWriteInIsAUsageError) {
  write("powder.yaml", kPowder);
  write("packing.yaml", kPacking);
  write("afile", "a file");
  struct Case {
    std::string arguments, message;
  };
  const Case cases[] = {
      {"run powder.yaml --out afile/sub --quiet", "--out afile/sub: "},
      {"prepare packing.yaml --out afile/p.csv --quiet", "--out afile/p.csv: "},
      {"run powder.yaml --out /sys/pdamp_polish/sub --quiet",
       "--out /sys/pdamp_polish/sub: cannot write in /sys"},
      {"prepare packing.yaml --out /sys/pdamp_polish/p.csv --quiet",
       "--out /sys/pdamp_polish/p.csv: cannot write in /sys"},
  };
  for (const Case& c : cases) {
    const CommandResult r = pdamp(c.arguments);
    EXPECT_EQ(r.exit_code, 2) << c.arguments << "\n" << r.err;
    EXPECT_NE(r.err.find("pdamp: error: " + c.message), std::string::npos) << c.arguments << "\n" << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  }
  EXPECT_NE(pdamp("run powder.yaml --out afile/sub --quiet").err.find("afile is a file, not a folder"),
            std::string::npos);
  EXPECT_EQ(read_file(dir_ / "afile"), "a file");
}

// Item 2: prepare --out follows run's rule. On c58ff28 a single target overwrote any file of that name, and
// a list of targets reran into its own earlier folder without a word.
TEST_F(PolishCli, PrepareRefusesAnEarlierOutputUnlessForcedAndNeverTouchesAFileItDidNotWrite) {
  // 510 grains of 2 mm: the largest overlap of so small a box depends on the rounding, 0.047 D50 at 0.57 in
  // gcc's build and 0.082 in clang's, so the bound is set well above both; this test is about --out.
  const std::string one = R"(kind: packing
packing_density: 0.565
cavity: {size: [0.012, 0.012, 0.03]}
powder:
  distribution: {d50: 2.0e-3}
preparation: {stiffness: 3000, deposition: grid, max_overlap: 0.15}
)";
  write("one.yaml", one);
  write("list.yaml", replaced(one, "packing_density: 0.565", "packing_density: [0.565, 0.57]"));
  write("mine.csv", "the user's table\n");
  const CommandResult foreign = pdamp("prepare one.yaml --out mine.csv --quiet --no-plot --force");
  EXPECT_EQ(foreign.exit_code, 2);
  EXPECT_NE(foreign.err.find("--out mine.csv: a file pdamp did not write"), std::string::npos) << foreign.err;
  EXPECT_EQ(read_file(dir_ / "mine.csv"), "the user's table\n");

  ASSERT_EQ(pdamp("prepare one.yaml --out p.csv --quiet --no-plot").exit_code, 0);
  const CommandResult again = pdamp("prepare one.yaml --out p.csv --quiet --no-plot");
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(
      again.err.find("--out p.csv: holds an earlier preparation (p.csv, p.summary.json, p.resolved.yaml)"),
      std::string::npos)
      << again.err;
  EXPECT_NE(again.err.find("--force"), std::string::npos);
  EXPECT_EQ(pdamp("prepare one.yaml --out p.csv --quiet --no-plot --force").exit_code, 0);
  EXPECT_NE(read_file(dir_ / "p.csv").find("# format: pdamp packing"), std::string::npos);

  ASSERT_EQ(pdamp("prepare list.yaml --out list --quiet --no-plot").exit_code, 0);
  write("list/notes.txt", "the user's notes");
  const CommandResult rerun = pdamp("prepare list.yaml --out list --quiet --no-plot");
  EXPECT_EQ(rerun.exit_code, 2);
  EXPECT_NE(rerun.err.find("--out list: holds an earlier preparation (compression.csv, packing_phi0.565.csv, "
                           "packing_phi0.570.csv, resolved.yaml, summary.json)"),
            std::string::npos)
      << rerun.err;
  const CommandResult forced = pdamp("prepare list.yaml --out list --no-plot --force");
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_NE(forced.out.find("--force: removed 5 files of the earlier preparation"), std::string::npos)
      << forced.out;
  EXPECT_EQ(read_file(dir_ / "list/notes.txt"), "the user's notes");
  EXPECT_TRUE(fs::exists(dir_ / "list/packing_phi0.570.csv"));
}

// Item 3: a folder left by a killed run (kill -9: its record and checkpoint, no summary.json) was said to
// hold "summary.json, config.resolved.yaml"; it now names what is there and how to go on.
TEST_F(PolishCli, AFolderLeftByAKilledRunNamesItsFilesAndTheResume) {
  write("powder.yaml", kPowder);
  fs::create_directories(dir_ / "killed");
  write("killed/config.resolved.yaml", "kind: dem\n");
  write("killed/checkpoint.bin", "a checkpoint");
  write("killed/energy.csv", "time\n");
  const CommandResult killed = pdamp("run powder.yaml --out killed --quiet");
  EXPECT_EQ(killed.exit_code, 2);
  EXPECT_NE(
      killed.err.find("--out killed: holds an earlier run (config.resolved.yaml, checkpoint.bin); it ended "
                      "without its summary.json (killed?), and pdamp run --resume killed goes on from its "
                      "last checkpoint"),
      std::string::npos)
      << killed.err;
  fs::remove(dir_ / "killed/checkpoint.bin");
  const CommandResult lost = pdamp("run powder.yaml --out killed --quiet");
  EXPECT_NE(lost.err.find("holds an earlier run (config.resolved.yaml); it ended without its summary.json "
                          "(killed?) and left no checkpoint"),
            std::string::npos)
      << lost.err;
  fs::create_directories(dir_ / "ranks");
  write("ranks/config.resolved.yaml", "kind: dem\n");
  write("ranks/checkpoint_r0.bin", "rank 0");
  write("ranks/checkpoint_r1.bin", "rank 1");
  const CommandResult ranks = pdamp("run powder.yaml --out ranks --quiet");
  EXPECT_NE(ranks.err.find("(config.resolved.yaml, checkpoint_r0..1.bin)"), std::string::npos) << ranks.err;
  EXPECT_NE(ranks.err.find("mpirun -np 2 pdamp run --resume ranks"), std::string::npos) << ranks.err;
  EXPECT_EQ(read_file(dir_ / "killed/energy.csv"), "time\n") << "a refused run leaves the folder as it was";
}

// Item 4: `check` was silent about a structural dt that `run` warns about. A solid 4 x 4 x 40 mm cantilever
// (its lowest mode near 2 kHz) at dt = 1e-4 s has about 5 steps per period.
TEST_F(PolishCli, CheckGivesRunsWarningOfAStructuralStepThatDoesNotResolveTheLowestMode) {
  const std::string structure = R"(kind: structure
time: {dt: DT, duration: 2.0e-3, rho_inf: 0.8}
mesh:
  box: {size: [0.004, 0.004, 0.040], element_size: 0.002}
material: {density: 8000, youngs_modulus: 175.0e9, poisson: 0.27}
clamp: [{node_set: clamp}]
monitor: monitor
)";
  write("coarse.yaml", replaced(structure, "DT", "1.0e-4"));
  write("fine.yaml", replaced(structure, "DT", "2.5e-6"));
  const CommandResult coarse = pdamp("check coarse.yaml");
  EXPECT_EQ(coarse.exit_code, 0) << coarse.err;
  EXPECT_NE(coarse.err.find("pdamp check: warning: time.dt 0.0001 s resolves the structure's lowest mode ("),
            std::string::npos)
      << coarse.err;
  EXPECT_NE(coarse.err.find("fewer than 20"), std::string::npos) << coarse.err;
  EXPECT_NE(coarse.out.find("steps per period of the structure's lowest mode"), std::string::npos)
      << coarse.out;
  const CommandResult run = pdamp("run coarse.yaml --out run --quiet --no-plot");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  // The same words as run's warning, after each program's name.
  const std::string words = coarse.err.substr(coarse.err.find("time.dt"));
  EXPECT_NE(run.err.find(words.substr(0, words.find('\n'))), std::string::npos) << run.err << "\n"
                                                                                << coarse.err;
  const CommandResult fine = pdamp("check fine.yaml");
  EXPECT_EQ(fine.exit_code, 0);
  EXPECT_EQ(fine.err.find("warning"), std::string::npos) << fine.err;
}

// Item 5: "powder.friction: missing" said nothing of the 'fricton' beside it.
TEST_F(PolishCli, AMisspeltKeyIsNamedWithTheNearestAllowedSpelling) {
  write("required.yaml", replaced(kPowder, "friction: 0.4", "fricton: 0.4"));
  const CommandResult required = pdamp("check required.yaml");
  EXPECT_EQ(required.exit_code, 2);
  EXPECT_NE(required.err.find("required.yaml: powder.friction: missing, expected a number; unknown key "
                              "'fricton' beside it (did you mean 'friction'?)"),
            std::string::npos)
      << required.err;
  write("swapped.yaml", replaced(kPowder, "time:", "tiem:"));
  const CommandResult swapped = pdamp("check swapped.yaml");
  EXPECT_NE(swapped.err.find("time: missing, expected a mapping; unknown key 'tiem' beside it (did you mean "
                             "'time'?)"),
            std::string::npos)
      << swapped.err;
  write("optional.yaml", kPowder + "neighbour: {skinn: 1.0e-4}\n");
  const CommandResult optional = pdamp("check optional.yaml");
  EXPECT_EQ(optional.exit_code, 2);
  EXPECT_NE(optional.err.find("neighbour.skinn: unknown key; allowed here:"), std::string::npos)
      << optional.err;
  EXPECT_NE(optional.err.find(" (did you mean 'skin'?)\n"), std::string::npos) << optional.err;
  write("far.yaml", kPowder + "neighbour: {colour: 1}\n");
  EXPECT_EQ(pdamp("check far.yaml").err.find("did you mean"), std::string::npos)
      << "no guess for a key nothing allowed resembles";
}

// Item 6: "(top level): a list, expected a mapping" named no file.
TEST_F(PolishCli, AFileWhoseTopLevelIsAListIsNamed) {
  write("list.yaml", "- kind: dem\n- time: 1\n");
  for (const std::string command : {"check", "run", "prepare"}) {
    const CommandResult r = pdamp(command + " list.yaml");
    EXPECT_EQ(r.exit_code, 2) << command;
    EXPECT_NE(r.err.find("list.yaml: (top level): a list, expected a mapping"), std::string::npos)
        << command << ": " << r.err;
  }
}

// Item 7: "A subcommand is required".
TEST_F(PolishCli, AnUnknownCommandIsNamedWithTheRealOnes) {
  const CommandResult r = pdamp("nosuchcmd case.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(
      r.err.find("unknown command 'nosuchcmd'; the commands are run, check, modes, bench, prepare, study, "
                 "analyze, analytic, cache"),
      std::string::npos)
      << r.err;
  EXPECT_EQ(pdamp("--version").exit_code, 0) << "an option first is not a command";
}

// Item 8: "--no-plot{false}", "--rebuild{false}", and prepare --out as "Packing file".
TEST_F(PolishCli, HelpShowsFlagsWithoutTheirValuesAndPrepareOutAsFileOrFolder) {
  for (const std::string command : {"run", "prepare", "study", "bench dem"}) {
    const CommandResult r = pdamp(command + " --help");
    EXPECT_EQ(r.exit_code, 0) << command;
    EXPECT_EQ(r.out.find("{false}"), std::string::npos) << command << ":\n" << r.out;
    EXPECT_EQ(r.out.find("{true}"), std::string::npos) << command << ":\n" << r.out;
  }
  EXPECT_NE(pdamp("run --help").out.find("  --no-plot "), std::string::npos);
  EXPECT_NE(pdamp("bench dem --help").out.find("  --rebuild "), std::string::npos);
  EXPECT_NE(pdamp("prepare --help").out.find("--out TEXT                  FILE|DIR"), std::string::npos)
      << pdamp("prepare --help").out;
}

// Item 9: `modes --with-powder-mass` cached a prepared packing under ./results/packings and `run --out X`
// under X/../packings, so the same packing was prepared twice. There is one cache now, the user's
// ($PDAMP_PACKING_CACHE, else $XDG_CACHE_HOME/pdamp/packings, else ~/.cache/pdamp/packings), and `pdamp cache
// list|clear` shows and empties it.
TEST_F(PolishCli, ModesAndRunsAnywhereShareOnePackingCacheThatCacheListsAndClears) {
  // 120-odd grains of 1 mm: one grain is 0.006 of the cavity, so the tolerance allows a grain either way
  // (clang's build reaches 0.5589, gcc's 0.5600); this test is about where the packing goes.
  write("damper.yaml", replaced(kSmallDamper, R"(packing:
  generate:
    distribution: {d50: 1.0e-3}
    arrangement: grid
    region: {min: [0.001, 0.001, 0.002], max: [0.005, 0.005, 0.018]})",
                                R"(packing:
  prepare:
    packing_density: 0.56
    cavity: {size: [0.004, 0.004, 0.016]}
    preparation: {deposition: grid, friction: 0.2, tolerance: 0.01}
    powder: {distribution: {d50: 1.0e-3}})"));
  const std::string xdg = "env -u PDAMP_PACKING_CACHE XDG_CACHE_HOME=" + quoted((dir_ / "xdg").string()) +
                          " " + quoted(PDAMP_BINARY) + " ";
  const fs::path cache = dir_ / "xdg" / "pdamp" / "packings";
  const CommandResult before = shell(xdg + "check damper.yaml </dev/null");
  ASSERT_EQ(before.exit_code, 0) << before.err;
  EXPECT_NE(
      before.out.find("is not in the packing cache yet: the run prepares it first (" + cache.string() + ")"),
      std::string::npos)
      << before.out;
  const CommandResult modes = shell(xdg + "modes damper.yaml --count 1 --with-powder-mass </dev/null");
  ASSERT_EQ(modes.exit_code, 0) << modes.err;
  auto files = [](const fs::path& folder) {
    std::vector<std::string> names;
    if (fs::is_directory(folder))
      for (const fs::directory_entry& e : fs::directory_iterator(folder))
        names.push_back(e.path().filename());
    return names;
  };
  ASSERT_EQ(files(cache).size(), 1u) << "modes prepares the packing into the cache";
  const fs::path packing = cache / files(cache).front();
  const auto made = fs::last_write_time(packing);
  EXPECT_NE(shell(xdg + "check damper.yaml </dev/null").out.find("is in the packing cache"),
            std::string::npos);
  const CommandResult run = shell(xdg + "run damper.yaml --out elsewhere/run --quiet --no-plot </dev/null");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(files(cache).size(), 1u) << "the run reads the packing modes prepared";
  EXPECT_EQ(fs::last_write_time(packing), made);
  EXPECT_FALSE(fs::exists(dir_ / "elsewhere" / "packings"));
  EXPECT_FALSE(fs::exists(dir_ / "results" / "packings"));
  EXPECT_NE(read_file(dir_ / "elsewhere/run/config.resolved.yaml").find(packing.filename().string()),
            std::string::npos);

  const CommandResult list = shell(xdg + "cache list </dev/null");
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_NE(list.out.find("packing cache: " + cache.string()), std::string::npos) << list.out;
  EXPECT_NE(list.out.find(packing.filename().string()), std::string::npos) << list.out;
  EXPECT_NE(list.out.find("D50 1 mm"), std::string::npos) << list.out;
  EXPECT_NE(list.out.find("(target 0.56), seed 1"), std::string::npos) << list.out;
  EXPECT_NE(list.out.find("1 file, "), std::string::npos) << list.out;
  write("xdg/pdamp/packings/notes.txt", "the user's");
  const CommandResult clear = shell(xdg + "cache clear </dev/null");
  ASSERT_EQ(clear.exit_code, 0) << clear.err;
  EXPECT_NE(clear.out.find("removed 1 file ("), std::string::npos) << clear.out;
  EXPECT_FALSE(fs::exists(packing));
  EXPECT_EQ(read_file(cache / "notes.txt"), "the user's") << "clear removes only what pdamp wrote";

  // Without XDG_CACHE_HOME: ~/.cache/pdamp/packings; a relative XDG_CACHE_HOME is ignored, as the XDG rule
  // says.
  const CommandResult home =
      shell("env -u PDAMP_PACKING_CACHE XDG_CACHE_HOME=relative HOME=" + quoted((dir_ / "home").string()) +
            " " + quoted(PDAMP_BINARY) + " cache list </dev/null");
  EXPECT_NE(
      home.out.find("packing cache: " + (dir_ / "home/.cache/pdamp/packings").string() + "\n0 files, 0.0 MB"),
      std::string::npos)
      << home.out;
  const CommandResult nowhere = shell("env -u PDAMP_PACKING_CACHE -u XDG_CACHE_HOME -u HOME " +
                                      quoted(PDAMP_BINARY) + " cache list </dev/null");
  EXPECT_EQ(nowhere.exit_code, 2);
  EXPECT_NE(nowhere.err.find("set PDAMP_PACKING_CACHE"), std::string::npos) << nowhere.err;
}

}  // namespace
