#pragma once
// Plots through python3-matplotlib: the program writes CSV, and a small script in scripts/ renders PNG.
#include <string>

namespace pdamp::io {

/// Where the plotting scripts are: $PDAMP_SCRIPTS if set, else the source tree's scripts/ folder.
std::string scripts_directory(const std::string& source_dir);

/// Runs `python3 SCRIPT ARGS...`; returns false (and says why on stderr) if python3 or matplotlib is missing
/// or the script fails. A missing plot never fails a run.
bool run_plot_script(const std::string& script, const std::string& arguments);

}  // namespace pdamp::io
