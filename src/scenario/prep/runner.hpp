#pragma once
// What every phase of the packing preparation shares (docs/prepare.md): the random numbers, the tally of the
// work, the checkpoints and stops, the stepping loop with its progress line, the container's walls, the rest
// criterion and the description of a packing. Internal to scenario: the phases (deposit.hpp, compress.hpp,
// cut.hpp, close.hpp, rest.hpp, fill.hpp) and the protocol that lists them (packing_preparation.cpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

#include "core/error.hpp"
#include "core/run_control.hpp"
#include "scenario/packing_preparation.hpp"

namespace pdamp::scenario::prep {

inline double sphere_volume(double r) {
  return 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

/// The preparation's random numbers, from one engine seeded by the case's seed: uniform in [-a, a].
class Jitter {
 public:
  explicit Jitter(std::uint64_t seed) : engine_(seed ^ 0x9e3779b97f4a7c15ull) {}
  double operator()(double a) { return a * (2.0 * static_cast<double>(engine_() >> 11) * 0x1.0p-53 - 1.0); }
  Vec3 vector(double a) { return {(*this)(a), (*this)(a), (*this)(a)}; }  // x, y, z drawn in this order
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

/// A sphere of radius r in grid cell `index` (pitch 2 r_max, cells from `corner`), shifted at random inside
/// the cell so that it stays in it: spheres in different cells never overlap.
Vec3 in_cell(const Vec3& corner, const std::size_t index[3], double pitch, double r_max, double r,
             Jitter& jitter);

/// The work of a whole preparation, shared by the bed's runner and every packing's (whose rests step copies
/// of the bed): steps and particle-steps done, so that one progress line moves forward through all the
/// phases, and its ETA weighs a step by its particles (the first rained layers cost little, the full bed
/// much).
struct WorkTally {
  std::int64_t steps = 0;
  double particle_steps = 0.0;
};

/// The preparation's checkpoints and stops (docs/reliability.md, "Restart and interruption"). A checkpoint is
/// written only after a step at which no phase loop checks anything (step_count % kSafeStepEvery == 1; the
/// loops check every 10, 20 or 50 steps): the state it holds is then that at the top of a loop's iteration,
/// which a resumed preparation re-enters, and the loops' own variables are part of the state `state` writes.
class PrepCheckpoints {
 public:
  using clock = std::chrono::steady_clock;
  explicit PrepCheckpoints(const RunControl& control) : control_(control), last_(clock::now()) {}
  /// The writer of the whole preparation's state once a phase loop can be re-entered; empty before (and in
  /// the gas fill).
  std::function<void(ArchiveWriter&)> state;

  /// After step `step` of the preparation (the bed's or a packing's engine `system`).
  void after_step(const PrepPowder& system, std::int64_t step);
  /// Where a resumed preparation goes on from: the checkpoint interval counts from there, and the progress
  /// line's rate from the work this process does.
  void resumed_at(const WorkTally& tally) {
    last_step_ = steps_before_ = tally.steps;
    work_before_ = tally.particle_steps;
  }
  /// The progress report's wall time, steps and work before this process (Progress::steps_before).
  void set_segment(Progress& progress) const {
    progress.wall_seconds = std::chrono::duration<double>(clock::now() - segment_start_).count();
    progress.steps_before = steps_before_;
    progress.work_before = work_before_;
  }

 private:
  static constexpr const char* kDuring = "the packing preparation";
  const RunControl& control_;
  clock::time_point last_;
  clock::time_point segment_start_ = clock::now();
  std::int64_t last_step_ = 0, steps_before_ = 0;
  double work_before_ = 0.0;
  int signal_ = 0;
};

/// The particle-steps still expected after a step, in every phase to come, for the progress line's ETA.
using RemainingWork = std::function<double()>;

/// Drives the system step by step through the phases, with progress reports, the overall time limit and the
/// checkpoints.
class PhaseRunner {
 public:
  using clock = std::chrono::steady_clock;
  /// `start`: when the preparation began (a packing's runner continues the bed's clock, so that the progress
  /// line and the wall times run on).
  PhaseRunner(PrepPowder& system, DemObserver& observer, double max_time, WorkTally& tally,
              clock::time_point start = clock::now(), PrepCheckpoints* checkpoints = nullptr)
      : system_(system),
        observer_(observer),
        max_time_(max_time),
        tally_(tally),
        start_(start),
        checkpoints_(checkpoints) {}
  /// The runner of a branch of the bed (a packing's closed box): the same tally, clock and checkpoints.
  PhaseRunner branch(PrepPowder& system, DemObserver& observer) const {
    return PhaseRunner(system, observer, max_time_, tally_, start_, checkpoints_);
  }
  WorkTally& tally() { return tally_; }

  /// One step; `remaining_work` gives the particle-steps still expected after it (asked only when a report is
  /// due). `extra_forces`, if given, adds forces between the engine's begin_step() and finish_step().
  template <typename Remaining>
  void step(const Remaining& remaining_work, const std::function<void()>& extra_forces = {}) {
    if (system_.time() + 0.5 * system_.params().dt > max_time_) {
      fail("the preparation did not finish within time.max_duration = {} s of simulated time", max_time_);
    }
    system_.begin_step();
    if (extra_forces) extra_forces();
    system_.finish_step();
    const double n = static_cast<double>(std::max<std::size_t>(system_.n_particles(), 1));
    ++tally_.steps;
    tally_.particle_steps += n;
    if (tally_.steps % 200 == 0) report(std::max(remaining_work(), n), n);
    if (checkpoints_) checkpoints_->after_step(system_, tally_.steps);
  }
  double seconds() const { return std::chrono::duration<double>(clock::now() - start_).count(); }

 private:
  void report(double rest, double n);

  PrepPowder& system_;
  DemObserver& observer_;
  double max_time_;
  WorkTally& tally_;
  clock::time_point start_;
  PrepCheckpoints* checkpoints_;
};

/// Whole steps of `dt` that cover `duration` (none for a duration <= 0).
inline std::int64_t steps_for(double duration, double dt) {
  return static_cast<std::int64_t>(std::ceil(std::max(0.0, duration) / dt));
}

constexpr std::size_t kFloor = 4, kPlate = 5;  // wall indices of the container: four sides, floor, plate

/// The container of the settle protocol: four side walls at the cavity's cross-section (side_wall_friction),
/// the floor (the preparation's friction: a rattler on a frictionless floor would spin for ever), and the
/// plate at height plate_z.
std::vector<dem::PlaneWall> container_walls(const PackingParams& p, double plate_z);

/// The translational kinetic energy at rest: below ratio x sum(m_i) g D50 (docs/prepare.md).
struct RestCriterion {
  double energy_scale = 0.0;  ///< sum(m_i) g D50 [J]
  double weight = 0.0;        ///< sum(m_i) g [N]
};
RestCriterion rest_criterion(const PrepPowder& system, const PackingParams& p);

/// At rest: little kinetic energy and, with `in_equilibrium`, the walls carry the weight to force_balance of
/// weight plus plate force. The kinetic energy alone is not enough there: an elastic oscillation of the
/// whole bed between floor and plate passes through zero velocity twice a period, with its largest force
/// imbalance just then.
bool at_rest(const PrepPowder& system, const PackingParams& p, bool in_equilibrium);

/// The bed's state for the compression record.
CompressionRow bed_row(const PrepPowder& system, const PackingParams& p);

/// The extraction (both methods): the particles of the box [0, cavity_size] between floor, plate and side
/// walls, at rest, and what describes them; then the check of the target's tolerance.
void extract_packing(const PrepPowder& system, const PackingParams& p, const PhaseRunner& run,
                     PreparedPacking& out);

}  // namespace pdamp::scenario::prep
