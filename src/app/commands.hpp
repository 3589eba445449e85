#pragma once
// The subcommands of pdamp. Each adds itself to the CLI11 app; main() parses and runs the chosen one.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>

#include "core/communicator.hpp"

namespace pdamp::app {

/// What main() runs after parsing: returns the process exit code.
using Action = std::function<int()>;

/// `world`: the processes of the run; `pdamp run` of a powder case (kind: dem) decomposes it over them.
void add_run_command(CLI::App& app, Action& action, const Communicator& world);
void add_check_command(CLI::App& app, Action& action);
void add_modes_command(CLI::App& app, Action& action);
void add_bench_command(CLI::App& app, Action& action);
void add_prepare_command(CLI::App& app, Action& action, const Communicator& world);
void add_study_command(CLI::App& app, Action& action);
void add_analyze_commands(CLI::App& app, Action& action);  // analyze and analytic

/// The packing cache of the runs in `runs_folder` (a study's variants, or the runs beside one run's folder):
/// `runs_folder/packings`, or where $PDAMP_PACKING_CACHE says. Damper runs keep the packings they prepare
/// there, and depositions at their own stiffness their beds (docs/prepare.md, "The bed cache").
std::filesystem::path packing_cache_of_runs_in(const std::filesystem::path& runs_folder);

/// Exit codes: 0 success, 1 the run failed, 2 bad input or usage.
inline constexpr int kExitRunFailed = 1;
inline constexpr int kExitBadInput = 2;

}  // namespace pdamp::app
