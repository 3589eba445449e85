#include "fem/runner.hpp"

#include "core/error.hpp"

namespace pdamp::fem {

RunSummary run_structure(const StructuralModel& model, const DynamicsParams& params, std::int64_t n_steps,
                         const StepObserver& observer) {
  PDAMP_REQUIRE(n_steps >= 0, "time.n_steps: {}, must be >= 0", n_steps);
  StructuralDynamics dynamics(model, params);
  const StepReport initial;
  if (observer) observer(StepView{model, dynamics.state(), initial});
  for (std::int64_t n = 0; n < n_steps; ++n) {
    const StepReport& report = dynamics.advance();
    if (observer) observer(StepView{model, dynamics.state(), report});
  }
  RunSummary summary;
  summary.n_steps = n_steps;
  summary.statistics = dynamics.statistics();
  summary.factor_nonzeros = dynamics.factor().factor_nonzeros();
  summary.analyse_seconds = dynamics.factor().analyse_seconds();
  return summary;
}

}  // namespace pdamp::fem
