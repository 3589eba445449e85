#include "io/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace pdamp::io {

ProgressLine::ProgressLine(std::string label, bool quiet)
    : label_(std::move(label)), quiet_(quiet), terminal_(isatty(fileno(stderr)) != 0) {}

std::string ProgressLine::format_duration(double seconds) {
  const long total = std::lround(std::max(0.0, seconds));
  const long h = total / 3600, m = (total / 60) % 60, s = total % 60;
  return h > 0 ? fmt::format("{}:{:02}:{:02}", h, m, s) : fmt::format("{}:{:02}", m, s);
}

void ProgressLine::update(const scenario::Progress& p) {
  if (quiet_ || p.wall_seconds < 3.0 || p.n_steps <= 0) return;
  const double interval = terminal_ ? 0.5 : 10.0;
  if (p.wall_seconds - last_print_ < interval && p.step < p.n_steps) return;
  last_print_ = p.wall_seconds;
  const bool by_work = p.work_total > 0.0;
  const double fraction =
      by_work ? p.work_done / p.work_total : static_cast<double>(p.step) / static_cast<double>(p.n_steps);
  const double rate = static_cast<double>(p.step - p.steps_before) / std::max(p.wall_seconds, 1e-9);
  const double eta =
      by_work ? (p.work_total - p.work_done) / std::max((p.work_done - p.work_before) / p.wall_seconds, 1e-9)
              : (p.n_steps - p.step) / std::max(rate, 1e-9);
  // Measured by work, the steps still to come are only a guess: the line names the steps done.
  const std::string steps =
      by_work ? fmt::format("step {}", p.step) : fmt::format("step {}/{}", p.step, p.n_steps);
  const std::string line = fmt::format("{}: {:5.1f}% | {} | t = {:.4e} s | {:.0f} steps/s | ETA {}", label_,
                                       100.0 * fraction, steps, p.time, rate, format_duration(eta));
  if (terminal_) {
    fmt::print(stderr, "\r{}\x1b[K", line);
  } else {
    fmt::print(stderr, "{}\n", line);
  }
  std::fflush(stderr);
  shown_ = true;
}

void ProgressLine::finish() {
  if (shown_ && terminal_) fmt::print(stderr, "\n");
  shown_ = false;
}

}  // namespace pdamp::io
