#include "scenario/decay_stop.hpp"

#include <fmt/format.h>

#include <cmath>
#include <optional>
#include <vector>

#include "analysis/damping.hpp"
#include "core/error.hpp"

namespace pdamp::scenario {

namespace {

/// The analysis of the first n samples of x, or nothing where it cannot be made yet (too few minima).
std::optional<analysis::DampingResult> analysis_of(const DecayStop& stop, std::span<const double> t,
                                                   std::span<const double> x, std::size_t n) {
  if (n < 3 || t[n - 1] <= stop.from) return std::nullopt;
  analysis::DecayOptions options;
  options.start_time = stop.from;
  try {
    return analysis::analyse_decay(t.first(n), x.first(n), options);
  } catch (const Error&) {
    return std::nullopt;
  }
}

/// Two values agree: both NaN, or within the tolerance (relative when `relative`).
bool agree(double a, double b, double tolerance, bool relative) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::abs(a - b) <= tolerance * (relative ? std::abs(a) : 1.0);
}

}  // namespace

bool decay_has_died(const DecayStop& stop, std::span<const double> t, std::span<const Vec3> u,
                    std::size_t interval, std::string* why) {
  PDAMP_REQUIRE(t.size() == u.size(), "decay stop: {} times and {} displacements", t.size(), u.size());
  if (!stop.enabled || interval == 0 || t.size() <= interval) return false;
  std::vector<double> x(u.size());  // the analysed component, for both analyses
  for (std::size_t k = 0; k < u.size(); ++k) x[k] = u[k][stop.component];
  const std::optional<analysis::DampingResult> a = analysis_of(stop, t, x, t.size());
  // The smoothing's period must come from its full count of opening extrema, as the longer run's will.
  if (!a || std::isnan(a->cut_time) || !(a->frequency_hz > 0.0) ||
      a->period_extrema < analysis::DecayOptions{}.period_extrema)
    return false;
  if (t.back() < a->cut_time + stop.periods_after_cut / a->frequency_hz) return false;
  const std::optional<analysis::DampingResult> b = analysis_of(stop, t, x, t.size() - interval);
  if (!b || a->extrema.size() != b->extrema.size()) return false;
  if (!agree(a->zeta_1, b->zeta_1, stop.zeta_tolerance, false) ||
      !agree(a->zeta_2, b->zeta_2, stop.zeta_tolerance, false) ||
      !agree(a->zeta_bar_5, b->zeta_bar_5, stop.zeta_tolerance, false) ||
      !agree(a->frequency_hz, b->frequency_hz, stop.frequency_tolerance, true))
    return false;
  if (why) {
    *why = fmt::format(
        "the decay died: the analysis stops at t = {:.6g} s ({} extrema), and the last {:.3g} s did not move "
        "its figures",
        a->cut_time, a->extrema.size(), t.back() - t[t.size() - 1 - interval]);
  }
  return true;
}

}  // namespace pdamp::scenario
