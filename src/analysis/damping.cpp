#include "analysis/damping.hpp"

#include <algorithm>
#include <numbers>

#include "core/error.hpp"

namespace pdamp::analysis {
namespace {

/// Index of the first sample at or after start_time (0 for NaN). Checks the series first.
std::size_t checked_start_index(std::span<const double> t, std::span<const double> x, double start_time) {
  PDAMP_REQUIRE(t.size() == x.size(), "time series: {} times but {} values", t.size(), x.size());
  PDAMP_REQUIRE(t.size() >= 3, "time series: {} samples, at least 3 needed", t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    PDAMP_REQUIRE(std::isfinite(t[i]) && std::isfinite(x[i]),
                  "time series: sample {} (t = {}, x = {}) is not finite", i, t[i], x[i]);
    PDAMP_REQUIRE(i == 0 || t[i] > t[i - 1], "time series: t[{}] = {} s does not increase after t[{}] = {} s",
                  i, t[i], i - 1, t[i - 1]);
  }
  if (std::isnan(start_time)) return 0;
  // A start given as a multiple of dt may differ from the stored times in the last digits.
  const double tolerance = 1e-6 * (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  PDAMP_REQUIRE(start_time <= t.back() - tolerance,
                "start time {} s is not before the last sample (t = {:.9g} s)", start_time, t.back());
  return static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), start_time - tolerance) - t.begin());
}

/// The extremum near sample c: vertex of the least-squares parabola through samples [lo, hi] (which hold c),
/// kept inside the window; the sample itself when the parabola curves the wrong way.
Extremum refine_extremum(std::span<const double> t, std::span<const double> x, std::size_t c, std::size_t lo,
                         std::size_t hi, bool is_minimum) {
  Extremum e{t[c], x[c], is_minimum, c};
  // Local, scaled coordinates keep the 3 x 3 normal equations well conditioned and small amplitudes about a
  // large offset exact.
  const double scale = t[std::min(c + 1, hi)] - t[c > lo ? c - 1 : c];
  double s[5] = {0, 0, 0, 0, 0}, r[3] = {0, 0, 0};
  for (std::size_t i = lo; i <= hi; ++i) {
    const double u = (t[i] - t[c]) / scale, y = x[i] - x[c];
    double p = 1.0;
    for (int k = 0; k < 5; ++k) {
      s[k] += p;
      if (k < 3) r[k] += p * y;
      p *= u;
    }
  }
  // Solve [s0 s1 s2; s1 s2 s3; s2 s3 s4] [c0 b a] = r by Cramer's rule.
  auto det3 = [](double a11, double a12, double a13, double a21, double a22, double a23, double a31,
                 double a32, double a33) {
    return a11 * (a22 * a33 - a23 * a32) - a12 * (a21 * a33 - a23 * a31) + a13 * (a21 * a32 - a22 * a31);
  };
  const double d = det3(s[0], s[1], s[2], s[1], s[2], s[3], s[2], s[3], s[4]);
  if (!(std::abs(d) > 0.0)) return e;
  const double c0 = det3(r[0], s[1], s[2], r[1], s[2], s[3], r[2], s[3], s[4]) / d;
  const double b = det3(s[0], r[0], s[2], s[1], r[1], s[3], s[2], r[2], s[4]) / d;
  const double a = det3(s[0], s[1], r[0], s[1], s[2], r[1], s[2], s[3], r[2]) / d;
  if (is_minimum ? !(a > 0.0) : !(a < 0.0)) return e;
  const double u_lo = (t[lo] - t[c]) / scale, u_hi = (t[hi] - t[c]) / scale;
  const double u = std::clamp(-b / (2.0 * a), u_lo, u_hi);
  e.t = t[c] + u * scale;
  e.x = x[c] + c0 + b * u + a * u * u;
  return e;
}

/// sum_k (Delta^p y_k)^2 of y_k = ln|x_k - x_eq|.
double difference_roughness(std::span<const Extremum> extrema, double equilibrium, int order) {
  std::vector<double> y(extrema.size());
  for (std::size_t k = 0; k < extrema.size(); ++k) y[k] = std::log(std::abs(extrema[k].x - equilibrium));
  for (int p = 0; p < order; ++p) {
    for (std::size_t k = 0; k + 1 < y.size(); ++k) y[k] = y[k + 1] - y[k];
    y.pop_back();
  }
  double sum = 0.0;
  for (double v : y) sum += v * v;
  return std::isfinite(sum) ? sum : std::numeric_limits<double>::infinity();
}

/// Centred moving average over 2 h + 1 samples, for the samples i with [i - h, i + h] inside [first, n);
/// the others keep their value (and are not used).
std::vector<double> moving_average(std::span<const double> x, std::size_t first, std::size_t h) {
  std::vector<double> out(x.begin(), x.end());
  const double reference = x[first];  // sums of small differences keep tiny amplitudes about a large offset
  for (std::size_t i = first + h; i + h < x.size(); ++i) {
    double sum = 0.0;
    for (std::size_t j = i - h; j <= i + h; ++j) sum += x[j] - reference;
    out[i] = reference + sum / static_cast<double>(2 * h + 1);
  }
  return out;
}

std::string count_of_minima(std::size_t n) {
  return fmt::format("{} local {}", n, n == 1 ? "minimum" : "minima");
}

}  // namespace

double log_decrement(double amplitude_start, double amplitude_end, int n_periods) {
  PDAMP_REQUIRE(amplitude_start > 0.0 && amplitude_end > 0.0,
                "log decrement: amplitudes {} and {} must be > 0", amplitude_start, amplitude_end);
  PDAMP_REQUIRE(n_periods >= 1, "log decrement: {} periods, must be >= 1", n_periods);
  return std::log(amplitude_start / amplitude_end) / n_periods;
}

double damping_ratio_from_decrement(double delta) {
  return delta / std::sqrt(4.0 * std::numbers::pi * std::numbers::pi + delta * delta);
}

std::vector<Extremum> find_extrema(std::span<const double> t, std::span<const double> x,
                                   const DecayOptions& options) {
  const std::size_t first = checked_start_index(t, x, options.start_time);
  PDAMP_REQUIRE(options.reversal_fraction >= 0.0 && options.reversal_fraction < 1.0,
                "decay analysis: reversal fraction {}, must be in [0, 1)", options.reversal_fraction);
  PDAMP_REQUIRE(options.noise_floor_fraction >= 0.0, "decay analysis: noise floor fraction {}, must be >= 0",
                options.noise_floor_fraction);
  PDAMP_REQUIRE(options.vertex_half_window >= 1, "decay analysis: vertex half window {}, must be >= 1",
                options.vertex_half_window);
  const std::size_t n = t.size();
  std::vector<Extremum> extrema;
  if (n - first < 3) return extrema;
  const auto [lo_it, hi_it] = std::minmax_element(x.begin() + first, x.end());
  const double floor = options.noise_floor_fraction * (*hi_it - *lo_it);
  if (!(*hi_it - *lo_it > 0.0)) return extrema;
  const auto h = static_cast<std::size_t>(options.vertex_half_window);

  auto confirm = [&](std::size_t c, bool is_minimum) {
    if (c == first) return;  // the first sample is not known to be a local extremum
    extrema.push_back(
        refine_extremum(t, x, c, std::max(first, c >= h ? c - h : 0), std::min(n - 1, c + h), is_minimum));
  };
  auto threshold = [&](double swing) { return std::max(floor, options.reversal_fraction * std::abs(swing)); };

  // Hysteresis: the candidate is the running extreme since the last confirmed extremum; it is confirmed once
  // the signal has moved back from it by more than the threshold. Extrema therefore alternate.
  int direction = 0;  // 0 unknown, +1 looking for a maximum, -1 for a minimum
  std::size_t high = first, low = first, candidate = first;
  double last_value = x[first];  // value of the last confirmed extreme sample
  for (std::size_t i = first + 1; i < n; ++i) {
    if (direction == 0) {
      if (x[i] > x[high]) high = i;
      if (x[i] < x[low]) low = i;
      if (x[high] - x[i] > threshold(x[high] - x[first])) {
        confirm(high, false);
        last_value = x[high];
        direction = -1;
        candidate = i;
      } else if (x[i] - x[low] > threshold(x[first] - x[low])) {
        confirm(low, true);
        last_value = x[low];
        direction = +1;
        candidate = i;
      }
    } else if (direction < 0) {
      if (x[i] < x[candidate]) {
        candidate = i;
      } else if (x[i] - x[candidate] > threshold(last_value - x[candidate])) {
        confirm(candidate, true);
        last_value = x[candidate];
        direction = +1;
        candidate = i;
      }
    } else {
      if (x[i] > x[candidate]) {
        candidate = i;
      } else if (x[candidate] - x[i] > threshold(x[candidate] - last_value)) {
        confirm(candidate, false);
        last_value = x[candidate];
        direction = -1;
        candidate = i;
      }
    }
  }
  return extrema;
}

double fit_equilibrium(std::span<const Extremum> extrema, int difference_order) {
  PDAMP_REQUIRE(extrema.size() >= 3, "equilibrium fit: {} extrema, at least 3 needed", extrema.size());
  PDAMP_REQUIRE(difference_order >= 1, "equilibrium fit: difference order {}, must be >= 1",
                difference_order);
  double highest_minimum = -std::numeric_limits<double>::infinity();
  double lowest_maximum = std::numeric_limits<double>::infinity();
  for (const Extremum& e : extrema) {
    if (e.is_minimum) {
      highest_minimum = std::max(highest_minimum, e.x);
    } else {
      lowest_maximum = std::min(lowest_maximum, e.x);
    }
  }
  PDAMP_REQUIRE(highest_minimum < lowest_maximum,
                "equilibrium fit: no level lies between all minima and maxima (highest minimum {} m, lowest "
                "maximum {} m); the signal drifts or is not a decaying oscillation",
                highest_minimum, lowest_maximum);
  const int order = std::min<int>(difference_order, static_cast<int>(extrema.size()) - 1);
  const double width = lowest_maximum - highest_minimum;
  auto roughness = [&](double s) {
    return difference_roughness(extrema, highest_minimum + s * width, order);
  };

  // The roughness is infinite at both ends of (0, 1) and usually has one minimum; a grid finds its basin, a
  // golden-section search the minimum.
  constexpr int kGrid = 256;
  int best = 0;
  double best_value = std::numeric_limits<double>::infinity();
  for (int j = 0; j < kGrid; ++j) {
    const double value = roughness((j + 0.5) / kGrid);
    if (value < best_value) {
      best_value = value;
      best = j;
    }
  }
  double a = std::max(0.0, (best - 0.5) / kGrid), b = std::min(1.0, (best + 1.5) / kGrid);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = roughness(c), fd = roughness(d);
  for (int iteration = 0; iteration < 200 && b - a > 1e-15; ++iteration) {
    if (fc <= fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = roughness(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = roughness(d);
    }
  }
  return highest_minimum + 0.5 * (a + b) * width;
}

DampingResult analyse_decay(std::span<const double> t, std::span<const double> x,
                            const DecayOptions& options) {
  const std::size_t first = checked_start_index(t, x, options.start_time);
  PDAMP_REQUIRE(options.smoothing_fraction >= 0.0 && options.smoothing_fraction <= 0.5,
                "decay analysis: smoothing fraction {}, must be in [0, 0.5]", options.smoothing_fraction);
  const std::size_t n = t.size();
  DampingResult result;
  result.start_time = t[first];
  result.extrema = find_extrema(t, x, options);

  // Higher modes and contact chatter move the extrema of the fundamental (2 % of the second bending mode
  // moves them by 2 %). Two centred moving averages of a sixth of the period (a triangle of a third) damp
  // the second cantilever mode (6.3 f) about 800-fold, and change a decaying sinusoid only by a constant
  // factor and phase: ratios of amplitudes, zero crossings and the equilibrium stay as they are.
  std::vector<double> smoothed;
  std::span<const double> signal = x;
  if (options.smoothing_fraction > 0.0 && result.extrema.size() >= 3) {
    // From the opening raw extrema only: a decay that has died leaves noise extrema behind, whose spacing
    // wanders (docs/analysis.md, step 2).
    const std::size_t m = std::min(result.extrema.size(), std::max<std::size_t>(options.period_extrema, 3));
    result.period_extrema = m;
    const double period =
        2.0 * (result.extrema[m - 1].t - result.extrema.front().t) / static_cast<double>(m - 1);
    const double dt = (t.back() - t[first]) / static_cast<double>(n - 1 - first);
    bool uniform = true;
    for (std::size_t i = first; i + 1 < n; ++i)
      uniform = uniform && std::abs(t[i + 1] - t[i] - dt) <= 1e-3 * dt;
    const long half = std::lround(0.5 * (options.smoothing_fraction * period / dt - 1.0));
    if (!uniform) {
      result.notes.push_back("smoothing: not applied, the sampling is not uniform");
    } else if (half >= 1 && first + 4 * static_cast<std::size_t>(half) + 3 <= n) {
      const auto h = static_cast<std::size_t>(half);
      smoothed = moving_average(moving_average(x, first, h), first + h, h);
      const std::size_t lo = first + 2 * h, hi = n - 2 * h;  // where both windows hold samples after start
      DecayOptions inner = options;
      inner.start_time = kNotAvailable;
      result.extrema =
          find_extrema(t.subspan(lo, hi - lo), std::span<const double>(smoothed).subspan(lo, hi - lo), inner);
      for (Extremum& e : result.extrema) e.sample += lo;
      result.smoothing_samples = 2 * h + 1;
      signal = smoothed;
    }
  }

  // A decay that sinks into the noise, or whose equilibrium drifts (a settling powder changes the static
  // sag), ends in extrema on one side of any level: the analysis keeps the longest opening run of extrema
  // that one level separates, and says where it stopped.
  // The cut where no level lies between the minima and the maxima, if any: its note, time and the extrema it
  // saw. A noise floor that cuts earlier replaces that note by one that says both (the earlier cut applies).
  std::size_t level_note = std::string::npos, level_total = 0;
  double level_stop = 0.0;
  if (options.equilibrium_method == EquilibriumMethod::kDecayFit && result.extrema.size() >= 3) {
    std::size_t keep = 0;
    double highest_minimum = -std::numeric_limits<double>::infinity();
    double lowest_maximum = std::numeric_limits<double>::infinity();
    for (const Extremum& e : result.extrema) {
      (e.is_minimum ? highest_minimum : lowest_maximum) =
          e.is_minimum ? std::max(highest_minimum, e.x) : std::min(lowest_maximum, e.x);
      if (!(highest_minimum < lowest_maximum)) break;
      ++keep;
    }
    if (keep < result.extrema.size() && keep >= 3) {
      const Extremum& stop = result.extrema[keep];
      level_note = result.notes.size();
      level_stop = stop.t;
      level_total = result.extrema.size();
      result.notes.push_back(fmt::format(
          "analysis stops at t = {:.6g} s: from that extremum on (x = {:.3g} m) no level lies between all "
          "minima and maxima (noise, or a drifting equilibrium); {} of {} extrema used",
          stop.t, stop.x, keep, result.extrema.size()));
      result.extrema.resize(keep);
      result.cut_time = stop.t;
    }
  }
  auto count_extrema = [&result] {
    result.n_minima = result.n_maxima = 0;
    for (const Extremum& e : result.extrema) (e.is_minimum ? result.n_minima : result.n_maxima) += 1;
  };
  count_extrema();
  PDAMP_REQUIRE(result.n_minima >= 2,
                "{} after t = {:.9g} s, zeta_1 needs 2: the signal is too short or does not oscillate",
                count_of_minima(result.n_minima), result.start_time);

  auto fit = [&] {
    if (options.equilibrium_method == EquilibriumMethod::kGiven) {
      PDAMP_REQUIRE(std::isfinite(options.equilibrium), "decay analysis: given equilibrium {} is not finite",
                    options.equilibrium);
      result.equilibrium = options.equilibrium;
    } else {
      result.equilibrium = fit_equilibrium(result.extrema, options.equilibrium_difference_order);
    }
  };
  fit();
  // The noise floor (docs/analysis.md): from the first extremum whose amplitude about x_eq falls below it (or
  // that lies on the wrong side of x_eq) on, the extrema are noise and are left out; x_eq is fitted again to
  // those above, which may move the floor's cut, so twice more at most. Amplitude ratios do not depend on the
  // smoothing's gain, applied below.
  PDAMP_REQUIRE(options.amplitude_floor_fraction >= 0.0 && options.amplitude_floor_fraction < 1.0,
                "decay analysis: amplitude floor fraction {}, must lie in [0, 1)",
                options.amplitude_floor_fraction);
  std::size_t found = result.extrema.size();
  double floor_amplitude = 0.0, floor_stop = 0.0;
  for (int pass = 0; pass < 3 && options.amplitude_floor_fraction > 0.0; ++pass) {
    const std::vector<Extremum>& ex = result.extrema;
    const double x_eq = result.equilibrium;
    const double floor = options.amplitude_floor_fraction * std::abs(ex.front().x - x_eq);
    std::size_t above = ex.size(), minima_above = 0;
    for (std::size_t k = 0; k < ex.size(); ++k) {
      const double amplitude = ex[k].is_minimum ? x_eq - ex[k].x : ex[k].x - x_eq;
      if (amplitude < floor) {
        above = k;
        break;
      }
      minima_above += ex[k].is_minimum ? 1 : 0;
    }
    if (above == ex.size() || minima_above < 2 || above < 3) break;
    floor_amplitude = floor;
    floor_stop = ex[above].t;
    result.cut_time = floor_stop;
    result.extrema.resize(above);
    fit();
  }
  count_extrema();
  const double x_eq = result.equilibrium;
  for (const Extremum& e : result.extrema) {
    PDAMP_REQUIRE(e.is_minimum ? e.x < x_eq : e.x > x_eq,
                  "decay analysis: the {} at t = {} s (x = {} m) is not {} the equilibrium {} m",
                  e.is_minimum ? "minimum" : "maximum", e.t, e.x, e.is_minimum ? "below" : "above", x_eq);
  }

  const std::vector<Extremum>& ex = result.extrema;
  // Damped frequency from the crossings of x_eq between consecutive extrema (the release transient before the
  // first extremum and the tail after the last are left out). Noise may cross several times; their mean is
  // the crossing. An even number of half periods pairs up- with down-crossings, so that an error of x_eq,
  // which moves the two kinds of crossing in opposite directions, cancels.
  std::vector<std::pair<std::size_t, double>> crossings;  // half-period index, time
  for (std::size_t k = 0; k + 1 < ex.size(); ++k) {
    double sum = 0.0;
    int count = 0;
    for (std::size_t i = ex[k].sample; i < ex[k + 1].sample; ++i) {
      const double y0 = signal[i] - x_eq, y1 = signal[i + 1] - x_eq;
      if ((y0 < 0.0) != (y1 < 0.0)) {
        sum += t[i] + (t[i + 1] - t[i]) * y0 / (y0 - y1);
        ++count;
      }
    }
    if (count > 0) crossings.emplace_back(k, sum / count);
  }
  if (crossings.size() >= 2) {
    auto last = crossings.end() - 1;
    for (auto it = crossings.end() - 1; it != crossings.begin(); --it) {
      if ((it->first - crossings.front().first) % 2 == 0) {
        last = it;
        break;
      }
    }
    result.n_half_periods = last->first - crossings.front().first;
    result.frequency_hz =
        0.5 * static_cast<double>(result.n_half_periods) / (last->second - crossings.front().second);
  } else {
    result.notes.push_back("frequency_hz: fewer than 2 crossings of the equilibrium between extrema");
  }
  std::vector<double> minima_times;
  for (const Extremum& e : ex)
    if (e.is_minimum) minima_times.push_back(e.t);
  result.frequency_from_minima_hz =
      static_cast<double>(minima_times.size() - 1) / (minima_times.back() - minima_times.front());

  // The smoothing scales the fundamental by G = (sin(pi f N dt) / (N sin(pi f dt)))^2 (N samples per moving
  // average); amplitudes are scaled back to the signal's.
  if (result.smoothing_samples > 1 && std::isfinite(result.frequency_hz)) {
    const double dt = (t.back() - t[first]) / static_cast<double>(n - 1 - first);
    const double samples = static_cast<double>(result.smoothing_samples);
    const double ratio = std::sin(std::numbers::pi * result.frequency_hz * samples * dt) /
                         (samples * std::sin(std::numbers::pi * result.frequency_hz * dt));
    if (ratio > 0.1) result.smoothing_gain = ratio * ratio;
    for (Extremum& e : result.extrema) e.x = x_eq + (e.x - x_eq) / result.smoothing_gain;
  }
  for (const Extremum& e : result.extrema)
    if (e.is_minimum) result.minima_amplitudes.push_back(x_eq - e.x);
  if (floor_amplitude > 0.0) {
    const bool both = level_note != std::string::npos;
    if (both) result.notes.erase(result.notes.begin() + static_cast<std::ptrdiff_t>(level_note));
    result.notes.push_back(fmt::format(
        "analysis stops at t = {:.6g} s: from there the amplitudes lie below the noise floor, {} of the "
        "first ({:.3g} m); {} of {} extrema used{}",
        floor_stop, options.amplitude_floor_fraction, floor_amplitude / result.smoothing_gain, ex.size(),
        both ? level_total : found,
        both ? fmt::format(" (from t = {:.6g} s on no level lies between all minima and maxima either)",
                           level_stop)
             : std::string()));
  }

  const std::vector<double>& a = result.minima_amplitudes;
  const char* above_floor = floor_amplitude > 0.0 ? " above the noise floor" : "";
  result.zeta_1 = damping_ratio_from_decrement(log_decrement(a[0], a[1], 1));
  if (a.size() >= 3) {
    result.zeta_2 = damping_ratio_from_decrement(log_decrement(a[1], a[2], 1));
  } else {
    result.notes.push_back(fmt::format("zeta_2: needs 3 local minima after t = {:.9g} s, found {}{}",
                                       result.start_time, a.size(), above_floor));
  }
  if (a.size() >= 6) {
    result.zeta_bar_5 = damping_ratio_from_decrement(log_decrement(a[0], a[5], 5));
  } else {
    result.notes.push_back(fmt::format("zeta_bar_5: needs 6 local minima after t = {:.9g} s, found {}{}",
                                       result.start_time, a.size(), above_floor));
  }

  // One damping ratio per full cycle, on the minima side and on the maxima side.
  for (std::size_t k = 0; k + 2 < ex.size(); ++k) {
    const double a0 = std::abs(ex[k].x - x_eq), a1 = std::abs(ex[k + 2].x - x_eq);
    result.zeta_of_amplitude.push_back(CycleDamping{0.5 * (ex[k].t + ex[k + 2].t), std::sqrt(a0 * a1),
                                                    damping_ratio_from_decrement(std::log(a0 / a1)),
                                                    ex[k].is_minimum});
  }
  return result;
}

FrequencyShift frequency_shift(double frequency_hz, double empty_frequency_hz) {
  PDAMP_REQUIRE(std::isfinite(frequency_hz) && frequency_hz > 0.0,
                "frequency shift: frequency {} Hz, must be > 0", frequency_hz);
  PDAMP_REQUIRE(std::isfinite(empty_frequency_hz) && empty_frequency_hz > 0.0,
                "frequency shift: empty-structure frequency {} Hz, must be > 0", empty_frequency_hz);
  FrequencyShift shift;
  shift.frequency_hz = frequency_hz;
  shift.empty_frequency_hz = empty_frequency_hz;
  shift.shift_hz = frequency_hz - empty_frequency_hz;
  shift.relative = shift.shift_hz / empty_frequency_hz;
  return shift;
}

}  // namespace pdamp::analysis
