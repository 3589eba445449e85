#pragma once
// Damping of a free decay (docs/model.md section 6): local extrema of the tip displacement after the release,
// the equilibrium they oscillate about, logarithmic decrements and damping ratios, the damped frequency, and
// the amplitude-dependent damping ratio one value per cycle. docs/analysis.md explains the choices.
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace pdamp::analysis {

inline constexpr double kNotAvailable = std::numeric_limits<double>::quiet_NaN();

/// How the equilibrium x_eq, about which amplitudes are measured, is found.
enum class EquilibriumMethod {
  kDecayFit,  ///< x_eq that makes ln|x_k - x_eq| of successive extrema smoothest (geometric decay; default)
  kGiven,     ///< DecayOptions::equilibrium, e.g. a static solution
};

struct DecayOptions {
  /// Analyse samples with t >= start_time [s]; NaN: from the first sample. Pass the release time.
  double start_time = kNotAvailable;
  /// A reversal is an extremum only when the signal moves back from it by more than this fraction of the
  /// swing that led to it (and by more than the noise floor): wiggles smaller than that are not extrema.
  double reversal_fraction = 0.1;
  /// Absolute noise floor of reversals, as a fraction of the peak-to-peak range of x after start_time.
  double noise_floor_fraction = 1e-6;
  /// Amplitudes (about x_eq) below this fraction of the first extremum's are noise (docs/analysis.md, step
  /// 4): the analysis stops before the first extremum below it, x_eq is fitted to the extrema before, and a
  /// note says where; a ratio that needs more minima than lie above it is NaN, with its note. 0: no floor.
  double amplitude_floor_fraction = 3e-3;
  /// analyse_decay smooths the signal before it looks for extrema: two centred moving averages, each over
  /// this fraction of the period (estimated from the raw extrema); 0: no smoothing. find_extrema does not.
  double smoothing_fraction = 1.0 / 6.0;
  /// The period of the smoothing comes from the first this many raw extrema (six periods, what zeta_bar_5
  /// needs), so that neither the smoothing nor any figure depends on how far the run went on into the noise.
  std::size_t period_extrema = 13;
  /// Extrema are refined by a least-squares parabola through the 2 h + 1 samples around the extreme sample
  /// (h = 1: the parabola through 3 samples). A larger h averages noise.
  int vertex_half_window = 1;
  EquilibriumMethod equilibrium_method = EquilibriumMethod::kDecayFit;
  double equilibrium = kNotAvailable;  ///< [m], used with EquilibriumMethod::kGiven
  /// kDecayFit minimises the squared differences of this order of ln|x_k - x_eq| over the extrema k: order 2
  /// is exact for geometric (viscous) decay and nearly unbiased when the decay rate drifts with amplitude.
  int equilibrium_difference_order = 2;
};

/// A local extremum, refined between samples.
struct Extremum {
  double t = 0.0;  ///< [s]
  double x = 0.0;  ///< [m]
  bool is_minimum = false;
  std::size_t sample = 0;  ///< index of the extreme sample in the series
};

/// The damping ratio of one full cycle: between two consecutive minima, or two consecutive maxima.
struct CycleDamping {
  double t = 0.0;          ///< [s] middle of the cycle
  double amplitude = 0.0;  ///< [m] geometric mean of the two amplitudes about x_eq
  double zeta = 0.0;       ///< [-]
  bool from_minima = true;
};

struct DampingResult {
  double start_time = 0.0;                ///< [s] first sample analysed
  double equilibrium = 0.0;               ///< [m] x_eq
  std::vector<Extremum> extrema;          ///< alternating minima and maxima after start_time
  std::vector<double> minima_amplitudes;  ///< [m] x_eq - x at each minimum, in time order
  std::size_t n_minima = 0;
  std::size_t n_maxima = 0;
  double zeta_1 = kNotAvailable;        ///< 1st to 2nd minimum, n = 1
  double zeta_2 = kNotAvailable;        ///< 2nd to 3rd minimum, n = 1 (NaN with a note below 3 minima)
  double zeta_bar_5 = kNotAvailable;    ///< 1st to 6th minimum, n = 5 (NaN with a note below 6 minima)
  double frequency_hz = kNotAvailable;  ///< damped frequency from zero crossings of x - x_eq
  double frequency_from_minima_hz = kNotAvailable;  ///< from the spacing of the first and last minima
  std::size_t n_half_periods = 0;  ///< half periods between the zero crossings used for frequency_hz
  std::vector<CycleDamping> zeta_of_amplitude;  ///< per cycle, in time order, minima and maxima interleaved
  std::size_t smoothing_samples = 1;            ///< samples per moving average (1: not smoothed)
  std::size_t period_extrema = 0;  ///< raw extrema the smoothing's period came from (DecayOptions)
  double smoothing_gain = 1.0;     ///< gain of the smoothing at frequency_hz, divided out of the amplitudes
  /// [s] the extremum at which the analysis stopped, at the noise floor or where no level separates the
  /// minima from the maxima (the notes say which); NaN when it used every extremum it found.
  double cut_time = kNotAvailable;
  std::vector<std::string> notes;  ///< why a value is NaN
};

/// delta = (1/n) ln(a_start / a_end) for amplitudes n periods apart [-].
double log_decrement(double amplitude_start, double amplitude_end, int n_periods);

/// zeta = 1 / sqrt(1 + (2 pi / delta)^2) = delta / sqrt(4 pi^2 + delta^2) [-] (docs/model.md section 6);
/// keeps the sign of delta, so a growing oscillation gives a negative ratio.
double damping_ratio_from_decrement(double delta);

/// Alternating local extrema of x(t) for t >= start_time, each refined by a parabola. Reversals below the
/// thresholds of `options` and extrema on the first or last sample are not reported. Throws pdamp::Error for
/// unusable series (sizes differ, fewer than 3 samples, t not increasing, non-finite values, start after the
/// last sample).
std::vector<Extremum> find_extrema(std::span<const double> t, std::span<const double> x,
                                   const DecayOptions& options);

/// The equilibrium x_eq of a decaying oscillation from its alternating extrema: the value, between the
/// highest minimum and the lowest maximum, that minimises sum_k (Delta^p ln|x_k - x_eq|)^2 (p =
/// difference_order, reduced to n - 1 for n < p + 1 extrema). Throws pdamp::Error with fewer than 3 extrema
/// or when no level lies between all minima and all maxima.
double fit_equilibrium(std::span<const Extremum> extrema, int difference_order = 2);

/// The whole analysis of docs/model.md section 6: extrema of the smoothed signal
/// (DecayOptions::smoothing_fraction) after the start, x_eq, ratios, frequency, per-cycle ratios. Throws
/// pdamp::Error for an unusable series or fewer than 2 minima after the start; with 2 to 5 minima the values
/// that need more are NaN and `notes` says why.
DampingResult analyse_decay(std::span<const double> t, std::span<const double> x,
                            const DecayOptions& options = {});

/// The frequency of the damper against the empty structure's.
struct FrequencyShift {
  double frequency_hz = 0.0;
  double empty_frequency_hz = 0.0;
  double shift_hz = 0.0;  ///< frequency_hz - empty_frequency_hz (negative when the powder adds mass)
  double relative = 0.0;  ///< shift_hz / empty_frequency_hz
};

FrequencyShift frequency_shift(double frequency_hz, double empty_frequency_hz);

}  // namespace pdamp::analysis
