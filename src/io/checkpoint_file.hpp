#pragma once
// Checkpoint files (docs/reliability.md, "Restart and interruption"): a run's whole state in one binary file,
// DIR/checkpoint.bin, from which `pdamp run --resume DIR` goes on bit for bit.
//
// Layout: a magic line, then an archive (core/archive.hpp) of the header below and of the run's state. The
// header carries the format version, the engine's version and a hash of the case (its resolved keys, threads
// left out, and its particle and mesh data); a reader refuses a file whose format or engine differs, and the
// run refuses one whose case hash differs from the case it rebuilds. The case's own text and folder are in
// the header too, so that the folder alone is enough to go on.
//
// Writing is atomic: the file is written as checkpoint.bin.tmp, flushed to disk, and renamed over the
// previous checkpoint, so that a process killed at any moment leaves the previous checkpoint whole.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <fstream>
#include <functional>
#include <memory>
#include <string>

#include "core/archive.hpp"
#include "core/communicator.hpp"
#include "core/run_control.hpp"

namespace pdamp::io {

/// Incremented whenever the layout of any archived state changes.
inline constexpr std::uint32_t kCheckpointFormat = 1;
inline constexpr const char* kCheckpointName = "checkpoint.bin";

struct CheckpointHeader {
  std::uint32_t format = kCheckpointFormat;
  std::string engine = PDAMP_VERSION;
  std::string kind;  ///< dem, structure, damper
  std::uint64_t case_hash = 0;
  std::string case_file;  ///< as given to pdamp run
  std::string case_dir;   ///< absolute folder that relative paths in the case are read from
  std::string case_text;  ///< the case file's text
  std::int64_t step = 0;
  double time = 0.0;  ///< s
};

/// The hash of a case: its resolved keys without `threads` (a run may go on with other threads) and
/// `output.checkpoint_interval`, plus `data` (the particles' and the mesh's numbers, hashed by the caller).
std::uint64_t case_hash(const YAML::Node& resolved, std::uint64_t data);

/// Writes `path` atomically: the header, then `body`'s state.
void write_checkpoint(const std::string& path, const CheckpointHeader& header,
                      const std::function<void(ArchiveWriter&)>& body);

/// Makes `control` write its checkpoints to `path` with `header` (its step and time filled in at each write;
/// the header must outlive the control) and ask StopSignals whether to stop; `stop_after` > 0 acts as if
/// SIGINT arrived after that step (the fault-injection switch --stop-after-step).
void use_checkpoint_file(RunControl& control, const std::string& path, CheckpointHeader& header,
                         std::int64_t stop_after);
/// The same for one rank of a run on several (docs/scaling.md, "Checkpoints"): each rank writes its own
/// `path`, first under a new name, and renames it over the last once every rank's new file is whole; a stop
/// request on any rank stops every rank after the same step, and a checkpoint due by wall time on any rank
/// is written by all (RunControl::on_any_rank).
void use_rank_checkpoint_file(RunControl& control, const std::string& path, CheckpointHeader& header,
                              std::int64_t stop_after, const Communicator& world);

class CheckpointReader {
 public:
  /// Opens and checks the file's magic line, format and engine; the archive is then at the run's state.
  explicit CheckpointReader(const std::string& path);
  const CheckpointHeader& header() const { return header_; }
  ArchiveReader& archive() { return *archive_; }
  /// Refuses the checkpoint unless it was written for a case with this hash.
  void expect_case(std::uint64_t hash) const;
  /// Refuses the checkpoint unless the run's state used all of it.
  void expect_end();

 private:
  std::string path_;
  std::ifstream in_;
  std::unique_ptr<ArchiveReader> archive_;
  CheckpointHeader header_;
};

/// Throws unless every rank's checkpoint `reader` is of the same step (`what`: the folder or file named).
void expect_one_step(const CheckpointReader& reader, const Communicator& world, const std::string& what);

}  // namespace pdamp::io
