#pragma once
// What the fuzz harnesses share: a scratch folder of their own process, for readers that take a path, and the
// rule of what counts as a finding (docs/reliability.md, "Fuzzing"). A reader may refuse any input with
// pdamp::Error (pdamp's "bad input", exit 2); a crash, a sanitizer report, a hang, a leak, or any other
// exception escaping (which pdamp's main reports as an internal error, exit 1) is a finding. The harness lets
// such an exception escape, so that libFuzzer (and the replay test) stops on it.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"

namespace pdamp::fuzz {

/// A folder under the temporary directory, unique to this process and removed when it ends.
class ScratchFolder {
 public:
  ScratchFolder()
      : path_(std::filesystem::temp_directory_path() / ("pdamp_fuzz_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// Writes `size` bytes to `name` in the folder and returns its path.
  std::string write(const std::string& name, const std::uint8_t* data, std::size_t size) const {
    const std::filesystem::path file = path_ / name;
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    return file.string();
  }
  std::string write(const std::string& name, const std::string& text) const {
    return write(name, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  }

 private:
  std::filesystem::path path_;
};

/// Runs `read`; a pdamp::Error is a clean refusal, anything else propagates.
template <typename Read>
void refuse_cleanly(Read&& read) {
  try {
    read();
  } catch (const pdamp::Error&) {
  }
}

}  // namespace pdamp::fuzz
