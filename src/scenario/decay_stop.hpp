#pragma once
// A damper run that ends once its free decay has died (docs/analysis.md, "Ending a run once the decay has
// died"): the analysis of the tip's history has stopped at the noise floor, and the steps since have not
// moved the damping figures.

#include <cstddef>
#include <span>
#include <string>

#include "core/vec3.hpp"

namespace pdamp::scenario {

/// The rule (analysis.stop_when_decayed of a damper case). Checked once per period of the empty structure's
/// lowest mode: the analysis of the whole history (A) and of the history one check earlier (B).
struct DecayStop {
  bool enabled = false;
  double from = 0.0;  ///< the analysis's first time [s] (analysis.from, by default the release)
  int component = 0;  ///< the monitor's analysed component: 0 x, 1 y, 2 z
  /// A and B agree: each damping ratio within zeta_tolerance, the frequency within frequency_tolerance of
  /// itself. A tenth and a hundredth of the chaos floor of docs/performance.md ("Multi-rate stepping").
  double zeta_tolerance = 1e-4;
  double frequency_tolerance = 1e-4;
  /// A stopped at the noise floor at least this many of its periods before the last sample: the smoothing
  /// loses a sixth of a period at the end, and an extremum is confirmed half a period after it.
  double periods_after_cut = 2.0;
};

/// Whether a run may end after its sample `t.size() - 1`: `interval` samples are one check (one period of
/// the empty structure). `why` gets the reason, for the summary and the log.
bool decay_has_died(const DecayStop& stop, std::span<const double> t, std::span<const Vec3> u,
                    std::size_t interval, std::string* why);

}  // namespace pdamp::scenario
