#pragma once
// Child processes run side by side, at most N at a time: the variants of a study, each a `pdamp run` of its
// own, so that a crash or an exit() in one cannot take the others with it.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace pdamp::app {

struct ChildProcess {
  std::vector<std::string> argv;  ///< argv[0] is the program's path
  std::string log_file;           ///< receives stdout and stderr; stdin is /dev/null
  bool append_log = false;        ///< append to the log (a run going on) rather than start it afresh
};

struct ChildOutcome {
  int exit_code = -1;  ///< the exit status, or -1 when a signal ended the process
  int signal = 0;      ///< the signal that ended it, else 0
  double wall_seconds = 0.0;
};

/// Starts the processes in list order, at most `max_parallel` at a time, and calls `on_finish(index,
/// outcome)` as each ends. Returns when all have ended. A process that cannot be started ends with exit
/// code 127 and the reason in its log file. When `stop_requested` returns a signal (SIGINT, SIGTERM sent to
/// this process), that signal is passed on to every running process, none is started any more, and the
/// function returns once the running ones have ended (each writes its checkpoint, docs/reliability.md).
void run_processes(const std::vector<ChildProcess>& processes, int max_parallel,
                   const std::function<void(std::size_t, const ChildOutcome&)>& on_finish,
                   const std::function<int()>& stop_requested = {});

}  // namespace pdamp::app
