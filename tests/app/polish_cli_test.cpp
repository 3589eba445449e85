// Issue 29's rough edges of the command line, each as a new user met it on c58ff28 (docs/reliability.md, the
// table's rows of issue 29): an --out under a file or in a folder pdamp cannot write in, prepare's --out, a
// folder left by a killed run, check's silence on a coarse structural step, a misspelt key, a YAML file whose
// top level is a list, an unknown command, and the help text.
#include <string>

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
  const std::string one = R"(kind: packing
packing_density: 0.565
cavity: {size: [0.012, 0.012, 0.03]}
powder:
  distribution: {d50: 2.0e-3}
preparation: {stiffness: 3000, deposition: grid}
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
                 "analyze, analytic"),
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

}  // namespace
