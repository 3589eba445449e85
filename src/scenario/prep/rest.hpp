#pragma once
// Phase 5 of the settle protocol, the rest (docs/prepare.md, "The procedure" and "The rests"): the closed
// box, its plate fixed at z = L, rests with the deposition's law if relaxation_law is `deposition` (else the
// compression's), with its weight back at once or along preparation.gravity_ramp.
//
// What the phase guarantees at its end, whatever replaces it:
// - at least rest_min (and the ramp's length) at the fixed plate;
// - at rest by both criteria, checked every 50 steps: the translational kinetic energy below
//   rest_kinetic_energy x sum(m) g D50, and the walls carrying the weight to rest_force_balance of weight
//   plus plate force;
// - within preparation.max_relaxation_time, or it fails naming the key.
#include "scenario/prep/runner.hpp"
#include "scenario/prep/state.hpp"

namespace pdamp::scenario::prep {

/// The rest of the closed box `system`, from its start (st.branch_resting 0: the law and the weight switch,
/// st.branch_t1 set) or from where a resumed checkpoint left it. `rest_min`: close.hpp's shortest_rest().
void rest_box(PrepPowder& system, const PackingParams& p, double target, PhaseRunner& run, ProtocolState& st,
              double rest_min);

}  // namespace pdamp::scenario::prep
