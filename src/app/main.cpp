// pdamp: particle-damper simulation. Parses the command line, runs the chosen subcommand, and turns any error
// into a message on stderr and a non-zero exit code.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <exception>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "core/communicator.hpp"
#include "core/error.hpp"

namespace {

/// CLI11's help without the values a flag sets ("--no-plot{false}" is shown as "--no-plot").
class Help : public CLI::Formatter {
 public:
  std::string make_option_name(const CLI::Option* opt, bool is_positional) const override {
    static const std::regex flag_value(R"(\{[^}]*\})");
    return std::regex_replace(CLI::Formatter::make_option_name(opt, is_positional), flag_value, "");
  }
};

/// The subcommands' names, in the order they were added.
std::vector<std::string> command_names(CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    names.push_back(sub->get_name());
  return names;
}

}  // namespace

int main(int argc, char** argv) {
  // MPI for the whole process when built with it (docs/scaling.md); otherwise the single serial process.
  const pdamp::MpiSession mpi(&argc, &argv);
  const pdamp::Communicator world = mpi.world();
  CLI::App app{"pdamp: DEM-FEM simulation of particle dampers", "pdamp"};
  app.formatter(std::make_shared<Help>());  // before the subcommands, which take their parent's formatter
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
  pdamp::app::add_cache_command(app, action);
  // A first word that names no command: CLI11 would only say that a subcommand is required.
  if (argc > 1 && argv[1][0] != '-') {
    const std::vector<std::string> names = command_names(app);
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      fmt::print(stderr, "pdamp: error: unknown command '{}'; the commands are {} (pdamp --help)\n", argv[1],
                 fmt::join(names, ", "));
      return pdamp::app::kExitBadInput;
    }
  }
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
