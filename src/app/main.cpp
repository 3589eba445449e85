// pdamp: particle-damper simulation. Parses the command line, runs the chosen subcommand, and turns any error
// into a message on stderr and a non-zero exit code.
#include <fmt/format.h>

#include <exception>

#include "app/commands.hpp"
#include "core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"pdamp: DEM-FEM simulation of particle dampers", "pdamp"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "pdamp " PDAMP_VERSION);
  pdamp::app::Action action;
  pdamp::app::add_run_command(app, action);
  pdamp::app::add_check_command(app, action);
  pdamp::app::add_modes_command(app, action);
  pdamp::app::add_bench_command(app, action);
  pdamp::app::add_prepare_command(app, action);
  pdamp::app::add_study_command(app, action);
  pdamp::app::add_analyze_commands(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : pdamp::app::kExitBadInput;
  }
  try {
    return action();
  } catch (const pdamp::Error& e) {
    fmt::print(stderr, "pdamp: error: {}\n", e.what());
    return pdamp::app::kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "pdamp: internal error: {}\n", e.what());
    return pdamp::app::kExitRunFailed;
  }
}
