#include "scenario/prep/rest.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pdamp::scenario::prep {

void rest_box(PrepPowder& system, const PackingParams& p, double target, PhaseRunner& run, ProtocolState& st,
              double rest_min) {
  const Vec3 size = p.cavity_size;
  const double area = size.x * size.y;
  const double dt = system.params().dt;
  const auto n_kept = static_cast<double>(system.n_particles());
  const double t0 = st.branch_t0;
  const RestPlan& plan = st.plan;
  constexpr std::int64_t kCheckEvery = 50;
  static_assert(kSafeStepEvery % kCheckEvery == 0, "a checkpoint step must not be a check step");
  // Gravity comes back at once, or along the ramp (PackingParams::gravity_ramp), set every kRampEvery steps
  // from the time since the rest began, so that a resumed rest sets what the uninterrupted one did.
  const bool ramp = !p.compression_gravity && p.gravity_ramp > 0.0;
  constexpr std::int64_t kRampEvery = 10;
  static_assert(kSafeStepEvery % kRampEvery == 0, "a checkpoint step must be a ramp step");
  auto ramp_gravity = [&](double since) {
    const double s =
        since >= p.gravity_ramp ? 1.0 : 0.5 * (1.0 - std::cos(std::numbers::pi * since / p.gravity_ramp));
    system.set_gravity(Vec3{0.0, 0.0, -s * p.gravity});
  };
  if (!st.branch_resting) {
    if (p.relax_with_deposition_law) system.set_contact_law(p.params.law);
    if (!p.compression_gravity && !ramp) system.set_gravity(Vec3{0.0, 0.0, -p.gravity});
    st.branch_t1 = system.time();
    st.branch_resting = 1;
  }
  const double t1 = st.branch_t1;
  const double shortest = ramp ? std::max(rest_min, p.gravity_ramp) : rest_min;
  while (true) {
    const double so_far = system.time() - t1;
    if (ramp && so_far <= p.gravity_ramp + kRampEvery * dt && system.step_count() % kRampEvery == 0)
      ramp_gravity(so_far);
    run.step([&] {
      return n_kept *
                 (steps_for(std::max(t1 + shortest, t0 + plan.rest_time) - system.time(), dt) + kCheckEvery) +
             plan.work_after;
    });
    if (system.step_count() % kCheckEvery != 0) continue;
    if (system.time() - t1 >= shortest && at_rest(system, p, true)) break;
    if (so_far > p.max_relaxation_time) {
      fail(
          "packing_density {}: the closed box did not come to rest within "
          "preparation.max_relaxation_time = {} s (kinetic energy {:.3g} J, at rest below {:.3g} J; plate "
          "pressure {:.4g} Pa): the {} law does not hold this density at rest, it creeps, or it needs a "
          "longer preparation.max_relaxation_time; docs/prepare.md",
          target, p.max_relaxation_time, system.kinetic_energy(),
          p.kinetic_energy_ratio * rest_criterion(system, p).energy_scale,
          std::abs(system.wall_force(kPlate).z) / area,
          p.relax_with_deposition_law ? "deposition's" : "compression's");
    }
  }
}

}  // namespace pdamp::scenario::prep
