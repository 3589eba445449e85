#include "io/checkpoint_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <vector>

#include "core/error.hpp"
#include "core/hash.hpp"

namespace pdamp::io {
namespace {

constexpr std::string_view kMagic = "pdamp checkpoint\n";

template <class Archive>
void archive_header(Archive& a, CheckpointHeader& h) {
  a("header.kind", h.kind), a("header.case_hash", h.case_hash), a("header.case_file", h.case_file);
  a("header.case_dir", h.case_dir), a("header.case_text", h.case_text), a("header.step", h.step);
  a("header.time", h.time);
}

/// Flushes the file's data to the disk, so that the rename cannot reach the disk before the data.
void sync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw Error(fmt::format("{}: cannot open to flush it to disk", path));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw Error(fmt::format("{}: cannot flush it to disk", path));
}

}  // namespace

std::uint64_t case_hash(const YAML::Node& resolved, std::uint64_t data) {
  YAML::Node key = YAML::Clone(resolved);
  key.remove("threads");
  if (key["output"] && key["output"].IsMap()) key["output"].remove("checkpoint_interval");
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << key;
  return Fnv1a().add(out.c_str()).add(&data, sizeof data).value();
}

void use_checkpoint_file(RunControl& control, const std::string& path, CheckpointHeader& header,
                         std::int64_t stop_after) {
  control.checkpoint = [path, &header](std::int64_t step, double time,
                                       const std::function<void(ArchiveWriter&)>& body) {
    header.step = step;
    header.time = time;
    write_checkpoint(path, header, body);
  };
  control.stop_requested = [stop_after](std::int64_t step) {
    if (stop_after > 0 && step == stop_after) StopSignals::request(SIGINT);
    return StopSignals::requested();
  };
}

void use_rank_checkpoint_file(RunControl& control, const std::string& path, CheckpointHeader& header,
                              std::int64_t stop_after, const Communicator& world) {
  control.checkpoint = [path, &header, world](std::int64_t step, double time,
                                              const std::function<void(ArchiveWriter&)>& body) {
    header.step = step;
    header.time = time;
    write_checkpoint(path + ".new", header, body);
    world.barrier();
    std::filesystem::rename(path + ".new", path);
  };
  control.stop_requested = [world, stop_after](std::int64_t step) {
    if (stop_after > 0 && step == stop_after) StopSignals::request(SIGINT);
    return static_cast<int>(world.max(static_cast<std::int64_t>(StopSignals::requested())));
  };
  control.on_any_rank = [world](bool due) { return world.any(due); };
}

void expect_one_step(const CheckpointReader& reader, const Communicator& world, const std::string& what) {
  const std::vector<std::int64_t> steps = world.all_gather(reader.header().step);
  const auto other = std::find_if(steps.begin(), steps.end(), [&](std::int64_t s) { return s != steps[0]; });
  if (other != steps.end())
    throw Error(fmt::format(
        "--resume {}: the ranks' checkpoints are of different steps ({} on rank 0, {} on rank {}): the run "
        "stopped while it was writing them; start it again",
        what, steps[0], *other, other - steps.begin()));
}

void write_checkpoint(const std::string& path, const CheckpointHeader& header,
                      const std::function<void(ArchiveWriter&)>& body) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(fmt::format("{}: cannot write the checkpoint", temporary));
    ArchiveWriter a(out);
    std::string magic(kMagic);
    a("magic", magic);
    std::uint32_t format = header.format;
    std::string engine = header.engine;
    a("format", format), a("engine", engine);
    CheckpointHeader h = header;
    archive_header(a, h);
    body(a);
    std::string end = "end";
    a("end", end);
    // The checksum of every byte before it: a reader refuses a damaged file before it reads any state.
    const std::uint64_t checksum = a.checksum();
    out.write(reinterpret_cast<const char*>(&checksum), sizeof checksum);
    out.flush();
    if (!out) throw Error(fmt::format("{}: writing the checkpoint failed (disk full?)", temporary));
  }
  sync_file(temporary);
  std::filesystem::rename(temporary, path);
}

CheckpointReader::CheckpointReader(const std::string& path) : path_(path), in_(path, std::ios::binary) {
  if (!in_) throw Error(fmt::format("{}: no checkpoint to go on from", path));
  // A pdamp checkpoint names itself in its first bytes; its checksum is read before any state, so that a
  // truncated or altered file is refused whole.
  in_.seekg(0, std::ios::end);
  const std::uint64_t size = static_cast<std::uint64_t>(in_.tellg());
  in_.seekg(0);
  std::string start(std::min<std::uint64_t>(size, 64), '\0');
  in_.read(start.data(), static_cast<std::streamsize>(start.size()));
  if (start.find(kMagic) == std::string::npos) throw Error(fmt::format("{}: not a pdamp checkpoint", path));
  in_.seekg(0);
  Fnv1a hash;
  std::vector<char> chunk(1 << 20);
  for (std::uint64_t left = size - sizeof(std::uint64_t); left > 0;) {
    const std::uint64_t n = std::min<std::uint64_t>(left, chunk.size());
    in_.read(chunk.data(), static_cast<std::streamsize>(n));
    hash.add(chunk.data(), n);
    left -= n;
  }
  std::uint64_t checksum = 0;
  in_.read(reinterpret_cast<char*>(&checksum), sizeof checksum);
  if (!in_ || checksum != hash.value())
    throw Error(fmt::format(
        "{}: damaged: its checksum does not match its contents (truncated, or altered after it was written)",
        path));
  in_.seekg(0);
  archive_ = std::make_unique<ArchiveReader>(in_, path);
  ArchiveReader& a = *archive_;
  std::string magic;
  a("magic", magic);
  a("format", header_.format);
  if (header_.format != kCheckpointFormat)
    a.fail(
        "checkpoint format {}, this pdamp reads format {} only; finish the run with the pdamp that wrote it",
        header_.format, kCheckpointFormat);
  a("engine", header_.engine);
  if (header_.engine != PDAMP_VERSION)
    a.fail("written by pdamp {}, this is pdamp {}; finish the run with the pdamp that wrote it",
           header_.engine, PDAMP_VERSION);
  archive_header(a, header_);
}

void CheckpointReader::expect_case(std::uint64_t hash) const {
  if (hash != header_.case_hash)
    archive_->fail(
        "written for another case (hash {:016x}, this case {:016x}): the case text, a file it reads (mesh, "
        "packing) or a key changed since; a checkpoint continues only the run that wrote it",
        header_.case_hash, hash);
}

void CheckpointReader::expect_end() {
  std::string end;
  (*archive_)("end", end);
  if (end != "end") archive_->fail("does not end where the run's state ends");
}

}  // namespace pdamp::io
