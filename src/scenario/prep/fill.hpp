#pragma once
// The gas fill (PackingMethod::fill, docs/prepare.md, "The gas fill"): one packing per target, a
// frictionless, elastic gas compressed affinely into the cavity without gravity, then put at rest.
//
// What it guarantees at its end: the particles lie inside the cavity's box at the target density within the
// tolerance, no overlap exceeded preparation.max_overlap x D50 during the compression (checked every 50
// steps), and the gas's random motion was held at its initial mean square by the thermostat.
#include "scenario/prep/runner.hpp"

namespace pdamp::scenario::prep {

PreparedPacking fill_packing(const PackingParams& p, PackingObserver& observer, const RunControl& control,
                             const PrepPowderMaker& maker);

}  // namespace pdamp::scenario::prep
