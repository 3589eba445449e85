#pragma once
// Structure-only runs (docs/model.md section 5 without powder): integrate n_steps and report every state to
// an observer, so that the io module can write monitor.csv, the energy ledger and VTU snapshots
// without the physics knowing any file format.
#include "core/run_control.hpp"
#include "fem/dynamics.hpp"

#include <cstdint>
#include <functional>

namespace pdamp::fem {

/// What the observer sees: the model (mesh, sets, DOF maps), the committed state, and how the step was
/// solved (empty report for the initial state, step 0).
struct StepView {
  const StructuralModel& model;
  const StructureState& state;
  const StepReport& report;
  Vec3 displacement(std::int32_t node) const { return state.node_displacement(node); }
  Vec3 velocity(std::int32_t node) const { return state.node_velocity(node); }
};
using StepObserver = std::function<void(const StepView&)>;

struct RunSummary {
  std::int64_t n_steps = 0;
  std::int64_t resumed_from_step = 0;  ///< the checkpoint's step when the run went on from one, else 0
  SolverStatistics statistics;
  std::int64_t factor_nonzeros = 0;
  double analyse_seconds = 0.0;
};

/// What a checkpoint of the run holds of its output, and how a resumed run takes it back.
struct OutputArchive {
  std::function<void(ArchiveWriter&)> save;
  std::function<void(ArchiveReader&)> resume;
};

/// Starts at rest at t = 0, calls `observer` for the initial state and after each of the n_steps
/// committed steps. Throws pdamp::Error (from Newton) if a step fails. Checkpoints and stops as `control`
/// says (pdamp::Interrupted); with control.resume it goes on from a checkpoint without repeating the
/// observer's initial call, bit for bit (docs/reliability.md).
RunSummary run_structure(const StructuralModel& model, const DynamicsParams& params, std::int64_t n_steps,
                         const StepObserver& observer, const RunControl& control = {},
                         const OutputArchive& output = {});

}  // namespace pdamp::fem
