#pragma once
// How a long run checkpoints and stops on request (docs/reliability.md, "Restart and interruption"). The run
// loops (scenario::run_dem_case, fem::run_structure, scenario::run_damper_case) take one; the app fills it
// with the checkpoint file's writer (io/checkpoint_file.hpp) and the signal flag (core/stop_signals.hpp), so
// that the physics knows neither files nor signals.
#include <fmt/format.h>

#include <cstdint>
#include <functional>

#include "core/archive.hpp"
#include "core/error.hpp"
#include "core/stop_signals.hpp"

namespace pdamp {

struct RunControl {
  /// Steps between checkpoints; 0: none, except the one a stop request writes.
  std::int64_t checkpoint_every = 0;
  /// Wall time between checkpoints [s]; 0: none by wall time (the packing preparation, whose length in steps
  /// is not known beforehand, uses this one).
  double checkpoint_wall_seconds = 0.0;
  /// Writes a checkpoint after `step` (simulated time `time`): `body` writes the run's state into the
  /// archive.
  std::function<void(std::int64_t step, double time, const std::function<void(ArchiveWriter&)>& body)>
      checkpoint;
  /// Polled after every step (its number): 0 to go on, else the number of the signal that asks the run to
  /// stop.
  std::function<int(std::int64_t step)> stop_requested;
  /// The archive to go on from, positioned at the run's state (after the file's header); null: from the
  /// start.
  ArchiveReader* resume = nullptr;
  /// Called once the run has read its state from `resume` (the file checks that nothing is left).
  std::function<void()> on_resumed;
  /// On several ranks: whether `due` holds on any rank (collective), so that a decision from the wall clock,
  /// which each rank reads on its own, is taken by all; empty on one process.
  std::function<bool(bool due)> on_any_rank;

  /// After step `step` of `n_steps`: a checkpoint when one is due or a stop is requested, then the stop
  /// (Interrupted). No checkpoint after the last step: the run is complete.
  void after_step(std::int64_t step, std::int64_t n_steps, double time,
                  const std::function<void(ArchiveWriter&)>& body) const;
};

/// The run loops whose state a checkpoint holds; the archive's first field says which wrote it.
enum class RunKind : std::uint32_t { kDem = 1, kStructure = 2, kDamper = 3, kPreparation = 4 };

/// The run loop's header in a checkpoint: the kind, the step it was written after and the run's step count.
/// A reader fills `step` and refuses a checkpoint of another kind or length.
template <class Archive>
void archive_run_header(Archive& a, RunKind kind, std::int64_t n_steps, std::int64_t& step) {
  auto tag = static_cast<std::uint32_t>(kind);
  std::int64_t n = n_steps;
  a("run.kind", tag), a("run.step", step), a("run.n_steps", n);
  if constexpr (Archive::kReading) {
    if (tag != static_cast<std::uint32_t>(kind) || n != n_steps)
      a.fail("a checkpoint of another run (kind {}, {} steps; this case: kind {}, {} steps)", tag, n,
             static_cast<std::uint32_t>(kind), n_steps);
  }
}

/// A run that stopped on request, after writing its checkpoint.
class Interrupted : public Error {
 public:
  /// `during`: what was stopped when it is not the run's steps ("the packing preparation").
  Interrupted(int signal, std::int64_t step, double time, bool checkpointed, const std::string& during = "")
      : Error(fmt::format("stopped by {} {} step {} (t = {:.9g} s){}", signal_name(signal),
                          during.empty() ? "after" : "during " + during + ", at its", step, time,
                          checkpointed ? "; the checkpoint holds that state" : "")),
        signal_(signal),
        step_(step),
        checkpointed_(checkpointed) {}
  int signal() const { return signal_; }
  bool checkpointed() const { return checkpointed_; }
  std::int64_t step() const { return step_; }

 private:
  int signal_;
  std::int64_t step_;
  bool checkpointed_;
};

inline void RunControl::after_step(std::int64_t step, std::int64_t n_steps, double time,
                                   const std::function<void(ArchiveWriter&)>& body) const {
  const int signal = stop_requested ? stop_requested(step) : 0;
  const bool due = checkpoint_every > 0 && step % checkpoint_every == 0 && step < n_steps;
  const bool write = checkpoint && (due || (signal != 0 && step < n_steps));
  if (write) checkpoint(step, time, body);
  if (signal != 0 && step < n_steps) throw Interrupted(signal, step, time, write);
}

}  // namespace pdamp
