#include "fem/runner.hpp"

#include "core/error.hpp"

namespace pdamp::fem {

RunSummary run_structure(const StructuralModel& model, const DynamicsParams& params, std::int64_t n_steps,
                         const StepObserver& observer, const RunControl& control,
                         const OutputArchive& output) {
  PDAMP_REQUIRE(n_steps >= 0, "time.n_steps: {}, must be >= 0", n_steps);
  StructuralDynamics dynamics(model, params);
  RunSummary summary;
  std::int64_t first = 0;
  if (control.resume) {
    ArchiveReader& a = *control.resume;
    std::int64_t step = 0;
    archive_run_header(a, RunKind::kStructure, n_steps, step);
    if (output.resume) output.resume(a);
    dynamics.archive_state(a);
    if (control.on_resumed) control.on_resumed();
    first = step;
    summary.resumed_from_step = step;
  } else {
    const StepReport initial;
    if (observer) observer(StepView{model, dynamics.state(), initial});
  }
  for (std::int64_t n = first; n < n_steps; ++n) {
    const StepReport& report = dynamics.advance();
    if (observer) observer(StepView{model, dynamics.state(), report});
    std::int64_t step = n + 1;
    control.after_step(step, n_steps, dynamics.state().time, [&](ArchiveWriter& a) {
      archive_run_header(a, RunKind::kStructure, n_steps, step);
      if (output.save) output.save(a);
      dynamics.archive_state(a);
    });
  }
  summary.n_steps = n_steps;
  summary.statistics = dynamics.statistics();
  summary.factor_nonzeros = dynamics.factor().factor_nonzeros();
  summary.analyse_seconds = dynamics.factor().analyse_seconds();
  return summary;
}

}  // namespace pdamp::fem
