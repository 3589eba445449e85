#pragma once
// The life of a run (docs/workflow.md, "The output folder"; docs/reliability.md, "Restart and interruption"):
// claim the output folder, run the case with its checkpoints and stop signals, write its record
// (config.resolved.yaml, summary.json) whether it finishes, fails or is interrupted, go on from a checkpoint,
// and the same on several ranks (docs/scaling.md). `pdamp run` parses its command line into RunOptions and
// calls run_case(); a test calls it the same way, without a command line.
//
// A module of its own between io and app: it writes the run's records through io, which sits above scenario.
#include <cstdint>
#include <filesystem>
#include <string>

#include "core/communicator.hpp"
#include "core/error.hpp"

namespace pdamp::runs {

/// Exit codes: 0 success, 1 the run failed, 2 bad input or usage; 128 + N for a stop by signal N.
inline constexpr int kExitRunFailed = 1;
inline constexpr int kExitBadInput = 2;

/// What `pdamp run` was asked.
struct RunOptions {
  std::string case_file;
  std::string out_dir;     ///< empty: default_out_folder(case_file)
  std::string resume_dir;  ///< go on with the run in this folder (case_file and out_dir empty then)
  int threads = 0;         ///< 0: the case's
  bool quiet = false;
  bool plot = true;
  bool force = false;
  std::int64_t stop_after_step = 0;  ///< fault injection: act as if SIGINT arrived after this step
};

/// Runs the case (or resumes the run) of `options` on the processes of `world`, returning the exit code.
/// Throws pdamp::Error for bad input before anything is written; a failure after the folder exists is in
/// its summary.json (status "failed", the reason) and exit code 1.
int run_case(const RunOptions& options, const Communicator& world);

/// The output folder before a run: a file of that name is a usage error; a folder holding an earlier run (its
/// summary.json or config.resolved.yaml) is refused unless `force`, which removes that run's files
/// (written_by_a_run) and keeps everything else.
void claim_out_folder(const std::filesystem::path& out_dir, bool force, bool quiet);

/// Whether a file in a run folder is one pdamp run writes: its tables, record, plots, checkpoints and
/// ParaView files. `--force` removes these and nothing else.
bool written_by_a_run(const std::string& name);

/// A run's folder when --out is not given: results/<case name>.
std::filesystem::path default_out_folder(const std::string& case_file);

/// The warning of a structural time step that resolves the structure's lowest mode (Hz) with fewer than
/// fem::kMinStepsPerFirstPeriod steps per period (docs/fem.md, "Unresolved modes"), or of a mode that could
/// not be computed; empty when dt resolves it. `pdamp run` records it in the summary, `pdamp check` prints
/// it.
std::string first_mode_warning(double first_mode_hz, double dt);

/// Runs `read`, prefixing any error with the case file's name.
template <typename Read>
auto read_or_name_file(const std::string& file, Read read) {
  try {
    return read();
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", file, e.what()));
  }
}

}  // namespace pdamp::runs
