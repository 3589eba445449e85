// The process's peak resident memory, for the run summaries (summary.json `peak_rss_mb`).
#pragma once

#include <fstream>
#include <string>

namespace pdamp {

/// Peak resident memory of this process [MB] (VmHWM of /proc/self/status), or 0 where /proc is not available.
inline double peak_rss_mb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0.0;
}

}  // namespace pdamp
