#pragma once
// SIGINT and SIGTERM as a request to stop (docs/reliability.md, "Restart and interruption"): while a
// StopSignals lives, the first such signal is recorded and the running step finishes; the run then writes a
// checkpoint and its summary (status "interrupted") and pdamp exits with 128 + the signal (130, 143). The
// handler is reset by its first signal, so a second Ctrl-C ends the process at once, as without pdamp.
//
// A signal handler can only reach static storage: the recorded signal is the one process-wide variable in
// pdamp, and only StopSignals touches it.
#include <string>

namespace pdamp {

class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  /// The signal received since construction, or 0.
  static int requested();
  /// Records `signal` as if it had arrived (the fault-injection switch --stop-after-step, tests).
  static void request(int signal);
};

/// "SIGINT", "SIGTERM", else "signal N".
std::string signal_name(int signal);

}  // namespace pdamp
