#pragma once
// How a running simulation reports: scenario code calls these hooks, the io module implements them (CSV, VTU,
// progress line), and the app connects the two. The physics never depends on a file format.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/archive.hpp"
#include "dem/dem_system.hpp"

namespace pdamp::scenario {

/// What a powder run shows its observer: one engine's state (EngineView), or a decomposed powder's, reduced
/// and gathered over the ranks (dem_case.cpp).
class PowderView {
 public:
  virtual ~PowderView() = default;
  virtual double time() const = 0;
  virtual const std::vector<dem::PlaneWall>& walls() const = 0;
  /// Every particle of the powder.
  virtual const dem::ParticleStore& particles() const = 0;
  virtual dem::EnergyLedger energy() const = 0;
  /// Force the particles exert on wall w [N].
  virtual Vec3 wall_force(std::size_t w) const = 0;
  /// Number of touching contacts of each particle, walls included, in the order of particles().
  virtual std::vector<int> contact_counts() const = 0;
  /// Index of the particle with the given id in particles(), or its size if there is none.
  dem::Index index_of(std::uint64_t id) const {
    const auto& ids = particles().id;
    return static_cast<dem::Index>(std::find(ids.begin(), ids.end(), id) - ids.begin());
  }
};

/// The view of one engine.
class EngineView final : public PowderView {
 public:
  explicit EngineView(const dem::DemSystem& system) : system_(system) {}
  double time() const override { return system_.time(); }
  const std::vector<dem::PlaneWall>& walls() const override { return system_.walls(); }
  const dem::ParticleStore& particles() const override { return system_.particles(); }
  dem::EnergyLedger energy() const override { return system_.energy(); }
  Vec3 wall_force(std::size_t w) const override { return system_.wall_force(w); }
  std::vector<int> contact_counts() const override { return system_.contact_counts(); }

 private:
  const dem::DemSystem& system_;
};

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
  virtual void on_series(const PowderView& powder) {}
  /// Called at t = 0 and then every snapshot interval (if any), with a running index.
  virtual void on_snapshot(const PowderView& powder, int index) {}
  /// Called every few hundred steps.
  virtual void on_progress(const Progress& progress) {}
  /// A checkpoint: what the output needs to go on (its files' lengths, its collections).
  virtual void save_output(ArchiveWriter& a) const {}
  /// Going on from a checkpoint, instead of starting: the files cut back to their lengths then.
  virtual void resume_output(ArchiveReader& a) {}
};

}  // namespace pdamp::scenario
