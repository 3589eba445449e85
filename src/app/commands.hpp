#pragma once
// The subcommands of pdamp. Each adds itself to the CLI11 app; main() parses and runs the chosen one.
#include <CLI/CLI.hpp>

#include <functional>

namespace pdamp::app {

/// What main() runs after parsing: returns the process exit code.
using Action = std::function<int()>;

void add_run_command(CLI::App& app, Action& action);
void add_check_command(CLI::App& app, Action& action);
void add_modes_command(CLI::App& app, Action& action);
void add_bench_command(CLI::App& app, Action& action);
void add_prepare_command(CLI::App& app, Action& action);

/// Exit codes: 0 success, 1 the run failed, 2 bad input or usage.
inline constexpr int kExitRunFailed = 1;
inline constexpr int kExitBadInput = 2;

}  // namespace pdamp::app
