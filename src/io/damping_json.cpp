#include "io/damping_json.hpp"

namespace pdamp::io {

void add_damping_json(JsonObject& out, const analysis::DampingResult& result) {
  std::vector<JsonObject> extrema, cycles;
  for (const analysis::Extremum& e : result.extrema) {
    JsonObject item;
    item.set("t_s", e.t).set("x_m", e.x).set("kind", e.is_minimum ? "min" : "max");
    extrema.push_back(item);
  }
  for (const analysis::CycleDamping& c : result.zeta_of_amplitude) {
    JsonObject item;
    item.set("t_s", c.t)
        .set("amplitude_m", c.amplitude)
        .set("zeta", c.zeta)
        .set("side", c.from_minima ? "min" : "max");
    cycles.push_back(item);
  }
  // JsonObject writes non-finite numbers as null.
  out.set("zeta_1", result.zeta_1)
      .set("zeta_2", result.zeta_2)
      .set("zeta_bar_5", result.zeta_bar_5)
      .set("frequency_hz", result.frequency_hz)
      .set("frequency_from_minima_hz", result.frequency_from_minima_hz)
      .set("n_half_periods", result.n_half_periods)
      .set("equilibrium_m", result.equilibrium)
      .set("start_s", result.start_time)
      .set("n_minima", result.n_minima)
      .set("n_maxima", result.n_maxima)
      .set("smoothing_samples", result.smoothing_samples)
      .set("extrema", extrema)
      .set("zeta_of_amplitude", cycles)
      .set("notes", result.notes);
}

void add_frequency_shift_json(JsonObject& out, const analysis::FrequencyShift& shift) {
  out.set("frequency_empty_hz", shift.empty_frequency_hz)
      .set("frequency_shift_hz", shift.shift_hz)
      .set("frequency_shift_relative", shift.relative);
}

}  // namespace pdamp::io
