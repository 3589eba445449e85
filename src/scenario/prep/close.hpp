#pragma once
// Phase 4 of the settle protocol, the closing (docs/prepare.md, "The procedure"): a plate closes the cut
// column from where the compression plate is, down to just above the kept particles within one step, then to
// z = L at the compression speed, slowing down to rest, with the compression's law.
//
// What the phase guarantees at its end: the plate stands at z = L, and no overlap exceeded
// preparation.max_overlap x D50 on the way (checked every 50 steps).
#include "scenario/prep/runner.hpp"
#include "scenario/prep/state.hpp"

namespace pdamp::scenario::prep {

/// The shortest rest of a closed box at its plate [s]: preparation.min_relaxation_time, or 50 shortest
/// contacts of the powder's law now.
double shortest_rest(const PrepPowder& system, const PackingParams& p);

/// The closing plate's motion from now on (not on a resume, which has it from the checkpoint); sets
/// st.branch_t0 and leaves st.branch_resting at 0.
void start_closing(PrepPowder& system, const PackingParams& p, ProtocolState& st);

/// The closing until the plate stops (or at once if st.branch_resting). `rest_min`: shortest_rest(), for the
/// progress line.
void close_box(PrepPowder& system, const PackingParams& p, double target, PhaseRunner& run,
               const ProtocolState& st, double rest_min);

}  // namespace pdamp::scenario::prep
