#pragma once
// The progress line of long runs on stderr: percent done, step rate and ETA. On a terminal it redraws one
// line; otherwise (logs, CI) it prints a line every ten seconds. Runs shorter than a few seconds print
// nothing.
#include <string>

#include "scenario/observer.hpp"

namespace pdamp::io {

class ProgressLine {
 public:
  explicit ProgressLine(std::string label, bool quiet = false);
  void update(const scenario::Progress& progress);
  void finish();

  /// "1:02:03" or "4:05".
  static std::string format_duration(double seconds);

 private:
  std::string label_;
  bool quiet_ = false;
  bool terminal_ = false;
  bool shown_ = false;
  double last_print_ = 0.0;
};

}  // namespace pdamp::io
