#include "scenario/prep/compress.hpp"

#include <cmath>

namespace pdamp::scenario::prep {

double compression_end(const PackingParams& p, double headroom) {
  return p.cavity_size.z + 0.5 * headroom;
}

void start_compression(PrepPowder& system, const PackingParams& p, double plate_start, double z_end) {
  const double t0 = system.time();
  const double approach = system.highest_top() + 0.01 * p.distribution.smallest_radius();
  PDAMP_REQUIRE(approach > z_end,
                "packing: the deposited bed's top {:.4g} m lies below the cavity's length "
                "plus half the headroom, {:.4g} m",
                approach, z_end);
  // From here on the powder's stiffness and dt (the deposition's may differ).
  system.set_stiffness(p.params.law.normal_stiffness, p.params.law.tangential_stiffness, p.params.dt);
  system.set_wall_motion(
      kPlate, compression_motion(t0, p.params.dt, plate_start, approach, z_end, p.compression_speed, 0.0));
  system.set_contact_law(p.compression_law());
  if (!p.compression_gravity) system.set_gravity(Vec3{});
  if (p.rotational_inertia_scale != 1.0) system.scale_rotational_inertia(p.rotational_inertia_scale);
}

void compress(PrepPowder& system, const PackingParams& p, PhaseRunner& run, ProtocolState& st,
              PreparationResult& result, const RemainingWork& remaining,
              const std::function<void(double)>& take) {
  const Vec3 size = p.cavity_size;
  const double area = size.x * size.y;
  const std::vector<double> targets = p.target_list();
  const double overlap_limit = p.max_overlap * p.distribution.d50;
  const double below_height = closing_height(p);
  constexpr std::int64_t kCheckEvery = 50;
  static_assert(kSafeStepEvery % kCheckEvery == 0, "a checkpoint step must not be a check step");
  while (st.k < targets.size()) {
    run.step(remaining);
    if (system.step_count() % kCheckEvery != 0) continue;
    const double overlap = system.max_overlap();
    const double phi = system.density_in_box(Vec3{}, size);
    // The volume of the particles that a packing taken now would keep: those below the closing's height.
    const double below = system.volume_below(below_height);
    if (overlap > overlap_limit) {
      fail(
          "packing_density {} is out of reach: with the plate at {:.4g} m (Phi {:.4f} in the cavity's box) "
          "the largest overlap is {:.3g} m = {:.3g} D50, above preparation.max_overlap = {} D50: the bed is "
          "jammed. A denser packing needs a lower preparation.compression.friction (now {}) or less rolling "
          "resistance, preparation.compression.rolling_friction (now {}); docs/prepare.md",
          targets[st.k], system.walls()[kPlate].point_at(system.time()).z, phi, overlap,
          overlap / p.distribution.d50, p.max_overlap, system.params().law.friction,
          system.params().law.rolling_friction);
    }
    if (phi - st.last_row_phi >= 0.001 || below >= targets[st.k] * area * size.z) {
      result.compression.push_back(bed_row(system, p));
      st.last_row_phi = phi;
    }
    take(below);
  }
}

void require_reachable(const PrepPowder& system, const PackingParams& p, const ProtocolState& st,
                       double z_end) {
  const std::vector<double> targets = p.target_list();
  if (st.k < targets.size() && system.time() >= system.walls()[kPlate].motion.times.back()) {
    fail(
        "packing_density {} is out of reach: the plate reached {:.4g} m with Phi {:.4f} in the cavity's box "
        "(a taller bed, preparation.headroom, or a denser deposition)",
        targets[st.k], z_end, system.density_in_box(Vec3{}, p.cavity_size));
  }
}

}  // namespace pdamp::scenario::prep
