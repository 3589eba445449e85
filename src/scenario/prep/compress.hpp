#pragma once
// Phase 2 of the settle protocol, the compression (docs/prepare.md, "The procedure"): a displacement-
// controlled plate drops to just above the deposited bed within one step and moves down at the compression
// speed, with the compression's law (and without weight, with compression.gravity false), through every
// target.
//
// What the phase guarantees at each target, when it hands the bed to the cut (compress()'s `take`):
// - the particles whose centres lie below L (1 + closing_strain) hold at least the target's volume;
// - no overlap beyond preparation.max_overlap x D50 so far, checked every 50 steps;
// - the compression record holds a bed row at least every 0.001 of Phi and at each target.
// A target the plate cannot reach before it stops at L + headroom / 2 fails (require_reachable()).
#include <functional>

#include "scenario/prep/runner.hpp"
#include "scenario/prep/state.hpp"

namespace pdamp::scenario::prep {

/// The height below which the particles of a packing taken now lie: L (1 + closing_strain).
inline double closing_height(const PackingParams& p) {
  return p.cavity_size.z * (1.0 + p.closing_strain);
}

/// The plate's stop: L plus half the headroom above the floor.
double compression_end(const PackingParams& p, double headroom);

/// The switch from the deposited bed to the compression: the powder's stiffness and dt, the plate's motion
/// from plate_start, the compression's law and gravity, and the rotational inertia's scale. Fails when the
/// bed's top lies below the plate's stop.
void start_compression(PrepPowder& system, const PackingParams& p, double plate_start, double z_end);

/// The compression until every target's packing is taken: each check step records the bed and calls
/// `take(volume below the closing height)`, which makes the packings that volume allows and advances st.k.
void compress(PrepPowder& system, const PackingParams& p, PhaseRunner& run, ProtocolState& st,
              PreparationResult& result, const RemainingWork& remaining,
              const std::function<void(double)>& take);

/// Fails when target st.k is not made and the plate has stopped.
void require_reachable(const PrepPowder& system, const PackingParams& p, const ProtocolState& st,
                       double z_end);

}  // namespace pdamp::scenario::prep
