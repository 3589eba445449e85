#include "app/process_pool.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <csignal>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>
#include <vector>

extern char** environ;

namespace pdamp::app {
namespace {

using Clock = std::chrono::steady_clock;

/// Starts one process; returns its pid, or -1 with the reason written to its log file.
pid_t spawn(const ChildProcess& process) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, process.log_file.c_str(),
                                   O_WRONLY | O_CREAT | (process.append_log ? O_APPEND : O_TRUNC), 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> argv;
  for (const std::string& arg : process.argv) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  // Each child in a process group of its own: a Ctrl-C at the terminal reaches only this process, which
  // passes it on once (a second SIGINT would end a child before its checkpoint, docs/reliability.md).
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attributes, 0);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, argv[0], &actions, &attributes, argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0) {
    std::ofstream(process.log_file) << fmt::format("cannot start {}: {}\n", process.argv[0],
                                                   std::strerror(error));
    return -1;
  }
  return pid;
}

}  // namespace

void run_processes(const std::vector<ChildProcess>& processes, int max_parallel,
                   const std::function<void(std::size_t, const ChildOutcome&)>& on_finish,
                   const std::function<int()>& stop_requested) {
  struct Running {
    std::size_t index;
    Clock::time_point start;
  };
  std::map<pid_t, Running> running;
  std::size_t next = 0;
  int passed_on = 0;  // the stop signal, once passed on to the running processes
  auto stop = [&] {
    const int signal = stop_requested ? stop_requested() : 0;
    if (signal != 0 && passed_on == 0) {
      passed_on = signal;
      for (const auto& [pid, run] : running) ::kill(pid, signal);
    }
    return passed_on != 0;
  };
  while ((next < processes.size() && !stop()) || !running.empty()) {
    while (next < processes.size() && !stop() &&
           static_cast<int>(running.size()) < std::max(1, max_parallel)) {
      const std::size_t index = next++;
      const pid_t pid = spawn(processes[index]);
      if (pid < 0) {
        ChildOutcome failed;
        failed.exit_code = 127;
        on_finish(index, failed);
        continue;
      }
      running.emplace(pid, Running{index, Clock::now()});
    }
    if (running.empty()) continue;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) {
        stop();
        continue;
      }
      throw std::runtime_error(fmt::format("waitpid: {}", std::strerror(errno)));
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;  // not one of ours
    ChildOutcome outcome;
    outcome.wall_seconds = std::chrono::duration<double>(Clock::now() - it->second.start).count();
    if (WIFEXITED(status)) {
      outcome.exit_code = WEXITSTATUS(status);
    } else if (WIFSIGNALED(status)) {
      outcome.signal = WTERMSIG(status);
    }
    const std::size_t index = it->second.index;
    running.erase(it);
    on_finish(index, outcome);
  }
}

}  // namespace pdamp::app
