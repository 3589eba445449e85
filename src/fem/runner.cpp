#include "fem/runner.hpp"

#include "core/error.hpp"

namespace pdamp::fem {

RunSummary run_structure(const StructuralModel& model, const DynamicsParams& params, std::int64_t n_steps,
                         const StepObserver& observer, const RunControl& control,
                         const OutputArchive& output) {
  PDAMP_REQUIRE(n_steps >= 0, "time.n_steps: {}, must be >= 0", n_steps);
  StructuralDynamics dynamics(model, params);
  RunSummary summary;
  constexpr std::uint32_t kStructureTag = 2;  // the run kinds' tags: 1 dem, 2 structure, 3 damper
  std::uint32_t kind_tag = kStructureTag;
  std::int64_t n_steps_archived = n_steps;
  auto archive_run = [&](auto& a, std::int64_t& step) {
    a("run.kind", kind_tag), a("run.step", step), a("run.n_steps", n_steps_archived);
  };
  std::int64_t first = 0;
  if (control.resume) {
    ArchiveReader& a = *control.resume;
    std::int64_t step = 0;
    archive_run(a, step);
    if (kind_tag != kStructureTag || n_steps_archived != n_steps)
      a.fail("a checkpoint of another run (kind {}, {} steps; this case: structure, {} steps)", kind_tag,
             n_steps_archived, n_steps);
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
      archive_run(a, step);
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
