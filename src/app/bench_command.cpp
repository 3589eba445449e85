// `pdamp bench dem`: throughput of the powder engine on a jammed packing (issue 2, section 7).
#include "app/commands.hpp"

namespace pdamp::app {

void add_bench_command(CLI::App& app, Action& action) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks");
  bench->require_subcommand(1);
  (void)action;
}

}  // namespace pdamp::app
