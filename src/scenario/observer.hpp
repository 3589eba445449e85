#pragma once
// How a running simulation reports: scenario code calls these hooks, the io module implements them (CSV, VTU,
// progress line), and the app connects the two. The physics never depends on a file format.
#include <cstdint>

#include "core/archive.hpp"

namespace pdamp::dem {
class DemSystem;
}

namespace pdamp::scenario {

struct Progress {
  std::int64_t step = 0;
  std::int64_t n_steps = 0;
  double time = 0.0;          ///< simulated time [s]
  double wall_seconds = 0.0;  ///< since the run started
  /// Optional measure of the work, for runs whose steps differ in cost (a preparation's rain adds particles,
  /// its rests step copies of fewer): when work_total > 0, the fraction done and the ETA come from these
  /// (particle-steps) rather than from the steps. n_steps must still be > 0 for the report to show.
  double work_done = 0.0;
  double work_total = 0.0;
  /// Steps done before this process started (a run resumed from a checkpoint): the rate counts only the
  /// others, over wall_seconds, which are then this process's.
  std::int64_t steps_before = 0;
  double work_before = 0.0;  ///< likewise, of work_done
};

class DemObserver {
 public:
  virtual ~DemObserver() = default;
  /// Called at t = 0 and then every series interval: one row of each time series.
  virtual void on_series(const dem::DemSystem& system) {}
  /// Called at t = 0 and then every snapshot interval (if any), with a running index.
  virtual void on_snapshot(const dem::DemSystem& system, int index) {}
  /// Called every few hundred steps.
  virtual void on_progress(const Progress& progress) {}
  /// A checkpoint: what the output needs to go on (its files' lengths, its collections).
  virtual void save_output(ArchiveWriter& a) const {}
  /// Going on from a checkpoint, instead of starting: the files cut back to their lengths then.
  virtual void resume_output(ArchiveReader& a) {}
};

}  // namespace pdamp::scenario
