#include "scenario/prep/close.hpp"

#include <algorithm>

#include "scenario/dem_case.hpp"

namespace pdamp::scenario::prep {

double shortest_rest(const PrepPowder& system, const PackingParams& p) {
  const double t_contact =
      shortest_contact_time(system.params().law, system.params().density, p.distribution.smallest_radius());
  return p.min_relaxation_time > 0.0 ? p.min_relaxation_time : 50.0 * t_contact;
}

void start_closing(PrepPowder& system, const PackingParams& p, ProtocolState& st) {
  const double dt = system.params().dt;
  st.branch_t0 = system.time();
  st.branch_resting = 0;
  const double z_plate = system.walls()[kPlate].point_at(st.branch_t0).z;
  const double z_top = system.highest_top();
  const double plate_ref = system.walls()[kPlate].point.z;
  system.set_wall_motion(
      kPlate, compression_motion(st.branch_t0, dt, z_plate,
                                 std::max(z_top, p.cavity_size.z) + 0.01 * p.distribution.smallest_radius(),
                                 p.cavity_size.z, p.compression_speed, p.deceleration_time, plate_ref));
}

void close_box(PrepPowder& system, const PackingParams& p, double target, PhaseRunner& run,
               const ProtocolState& st, double rest_min) {
  const double dt = system.params().dt;
  const auto n_kept = static_cast<double>(system.n_particles());
  const double t0 = st.branch_t0;
  const double t_stop = system.walls()[kPlate].motion.times.back();
  const double overlap_limit = p.max_overlap * p.distribution.d50;
  constexpr std::int64_t kCheckEvery = 50;
  static_assert(kSafeStepEvery % kCheckEvery == 0, "a checkpoint step must not be a check step");
  while (!st.branch_resting && system.time() < t_stop) {
    run.step([&] {
      return n_kept * steps_for(std::max(t_stop + rest_min, t0 + st.plan.rest_time) - system.time(), dt) +
             st.plan.work_after;
    });
    if (system.step_count() % kCheckEvery == 0 && system.max_overlap() > overlap_limit) {
      fail(
          "packing_density {}: closing the box at z = {:.4g} m the largest overlap reached {:.3g} m = {:.3g} "
          "D50, above preparation.max_overlap = {} D50",
          target, p.cavity_size.z, system.max_overlap(), system.max_overlap() / p.distribution.d50,
          p.max_overlap);
    }
  }
}

}  // namespace pdamp::scenario::prep
