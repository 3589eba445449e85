// pdamp: particle-damper simulation. Parses the command line, runs the chosen subcommand, and turns any error
// into a message on stderr and a non-zero exit code.
#include <fmt/format.h>

#include <exception>

#include "app/commands.hpp"
#include "core/communicator.hpp"
#include "core/error.hpp"

int main(int argc, char** argv) {
  // MPI for the whole process when built with it (docs/scaling.md); otherwise the single serial process.
  const pdamp::MpiSession mpi(&argc, &argv);
  const pdamp::Communicator world = mpi.world();
  CLI::App app{"pdamp: DEM-FEM simulation of particle dampers", "pdamp"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "pdamp " PDAMP_VERSION);
  pdamp::app::Action action;
  pdamp::app::add_run_command(app, action, world);
  pdamp::app::add_check_command(app, action);
  pdamp::app::add_modes_command(app, action);
  pdamp::app::add_bench_command(app, action);
  pdamp::app::add_prepare_command(app, action, world);
  pdamp::app::add_study_command(app, action);
  pdamp::app::add_analyze_commands(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : pdamp::app::kExitBadInput;
  }
  int code = 0;
  try {
    // Only `pdamp run` and `pdamp prepare` divide their work among ranks; any other command on several would
    // do the same work on each and write the same files from each (docs/scaling.md).
    if (!world.is_serial() && !app.got_subcommand("run") && !app.got_subcommand("prepare")) {
      const std::string name = app.get_subcommands().empty() ? "" : app.get_subcommands().front()->get_name();
      throw pdamp::Error(
          fmt::format("pdamp {} on {} ranks: only pdamp run (kind: dem and damper cases) and pdamp prepare "
                      "run on several ranks; run pdamp {} without mpirun (docs/scaling.md)",
                      name, world.size(), name));
    }
    code = action();
  } catch (const pdamp::Error& e) {
    fmt::print(stderr, "pdamp: error: {}\n", e.what());
    code = pdamp::app::kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "pdamp: internal error: {}\n", e.what());
    code = pdamp::app::kExitRunFailed;
  }
  // On several ranks a failure of one must end all: the others may wait for it in a collective. A run stopped
  // by a signal (128 + its number) stopped on every rank after the same step, and ends normally.
  const bool stopped = code > 128;
  if (code != 0 && !stopped && !world.is_serial()) world.abort(code);
  return code;
}
