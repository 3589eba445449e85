#pragma once
// Phase 3 of the settle protocol, the cut (docs/prepare.md, "The procedure"): on a copy of the compressed
// bed, the lowest particles by centre whose volume is nearest to the target's (Phi x cross-section x L) are
// kept, the others removed.
//
// What the phase guarantees: the kept particles' volume is the nearest to the target's volume that a count
// of the lowest particles (by centre, ties by id) gives; nothing else of the bed changes.
#include "scenario/prep/runner.hpp"

namespace pdamp::scenario::prep {

/// Cuts `system` to the target density's volume; returns the particles kept.
std::size_t cut_to_target(PrepPowder& system, const PackingParams& p, double target);

}  // namespace pdamp::scenario::prep
