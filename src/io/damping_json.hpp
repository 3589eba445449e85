#pragma once
// JSON of a decay analysis (analysis/damping.hpp), shared by `pdamp analyze` and the summary.json of runs.
#include "analysis/damping.hpp"
#include "io/json.hpp"

namespace pdamp::io {

/// Appends to `out`: zeta_1, zeta_2, zeta_bar_5 (null when not available, with the reason in notes),
/// frequency_hz, frequency_from_minima_hz, n_half_periods, equilibrium_m, start_s, n_minima, n_maxima,
/// smoothing_samples, extrema [{t_s, x_m, kind: "min" | "max"}], zeta_of_amplitude [{t_s, amplitude_m, zeta,
/// side: "min" | "max"}] and notes [strings].
void add_damping_json(JsonObject& out, const analysis::DampingResult& result);

/// Appends frequency_empty_hz, frequency_shift_hz and frequency_shift_relative.
void add_frequency_shift_json(JsonObject& out, const analysis::FrequencyShift& shift);

}  // namespace pdamp::io
