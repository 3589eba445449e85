// The default Newton tolerances (docs/fem.md) against tight ones: over the paper's excitation (ramp, hold,
// release, free oscillation) the monitor history must not move by more than 1e-5 of its amplitude. This is
// what justifies defaults that usually converge in one modified-Newton iteration per step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fem/runner.hpp"

namespace pdamp::fem {
namespace {

std::vector<double> monitor_history(const StructuralModel& model, const NewtonParams& newton,
                                    double* iterations) {
  DynamicsParams params;
  params.newton = newton;
  const std::int32_t monitor = model.mesh().single_node("monitor");
  std::vector<double> ux;
  const RunSummary summary = run_structure(
      model, params, 3600, [&](const StepView& view) { ux.push_back(view.displacement(monitor).x); });
  *iterations =
      static_cast<double>(summary.statistics.n_iterations) / static_cast<double>(summary.statistics.n_steps);
  return ux;
}

TEST(NewtonDefaults, MonitorHistoryAgreesWithTightTolerances) {
  // Hollow cantilever 8 x 8 x 40 mm with 2 mm walls, the paper's side load 1e5 Pa ramped over 5 ms... scaled
  // in time to this beam's ~10x higher frequency: ramp 0.5 ms, hold 0.1 ms, release, then 8 more periods.
  const Mesh mesh = make_box_mesh(
      BoxMeshParams{{0.008, 0.008, 0.040}, {{{0.002, 0.002, 0.002}, {0.004, 0.004, 0.030}}}, 0.002});
  StructureParams structure = paper_beam_params();
  structure.surface_loads[0].curve = TimeCurve{{{0.0, 0.0}, {5.0e-4, 1.0}, {6.0e-4, 1.0}, {6.0e-4, 0.0}}};
  const StructuralModel model(mesh, structure);

  NewtonParams tight;
  tight.residual_tolerance = 1e-10;
  tight.increment_tolerance = 1e-13;
  double iterations_default = 0.0, iterations_tight = 0.0;
  const std::vector<double> reference = monitor_history(model, tight, &iterations_tight);
  const std::vector<double> defaults = monitor_history(model, NewtonParams{}, &iterations_default);
  ASSERT_EQ(reference.size(), defaults.size());
  double amplitude = 0.0, worst = 0.0;
  for (std::size_t k = 0; k < reference.size(); ++k) {
    amplitude = std::max(amplitude, std::abs(reference[k]));
    worst = std::max(worst, std::abs(defaults[k] - reference[k]));
  }
  EXPECT_GT(amplitude, 1e-7);
  EXPECT_LT(worst, 1e-5 * amplitude);
  EXPECT_LT(iterations_default, iterations_tight);
  RecordProperty("max_deviation_over_amplitude", std::to_string(worst / amplitude));
  RecordProperty("iterations_per_step_default", std::to_string(iterations_default));
  std::printf("deviation/amplitude %.3e, iterations per step: default %.3f, tight %.3f\n", worst / amplitude,
              iterations_default, iterations_tight);
}

}  // namespace
}  // namespace pdamp::fem
