#pragma once
// The subcommands of pdamp. Each adds itself to the CLI11 app; main() parses and runs the chosen one.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>

#include "core/communicator.hpp"
#include "runs/run_life.hpp"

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
void add_cache_command(CLI::App& app, Action& action);

using runs::kExitBadInput;
using runs::kExitRunFailed;

}  // namespace pdamp::app
