#include "runs/packing_cache.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <regex>

#include "core/error.hpp"
#include "io/packing_files.hpp"

namespace pdamp::runs {

namespace {

std::string environment(const char* name) {
  const char* value = std::getenv(name);
  return value ? std::string(value) : std::string();
}

/// Whether a file in the cache is one pdamp writes there: packing_<hash>.csv, bed_<hash>.bin, and the partial
/// files (<name>.<pid>.part) a killed preparation leaves.
bool written_to_the_cache(const std::string& name) {
  static const std::regex pattern(R"((packing_[0-9a-f]{16}\.csv|bed_[0-9a-f]{16}\.bin)(\.[0-9]+\.part)?)");
  return std::regex_match(name, pattern);
}

}  // namespace

std::filesystem::path packing_cache() {
  namespace fs = std::filesystem;
  const std::string own = environment("PDAMP_PACKING_CACHE");
  if (!own.empty()) return fs::absolute(own).lexically_normal();
  const std::string xdg = environment("XDG_CACHE_HOME");
  // The XDG rule ignores a relative XDG_CACHE_HOME.
  if (!xdg.empty() && fs::path(xdg).is_absolute())
    return (fs::path(xdg) / "pdamp" / "packings").lexically_normal();
  const std::string home = environment("HOME");
  if (!home.empty()) return (fs::absolute(home) / ".cache" / "pdamp" / "packings").lexically_normal();
  throw Error(
      "the packing cache has no folder: set PDAMP_PACKING_CACHE (or XDG_CACHE_HOME or HOME) to where pdamp "
      "may "
      "keep the packings it prepares (docs/workflow.md, \"The packing cache\")");
}

std::vector<CacheEntry> cache_entries(const std::filesystem::path& folder) {
  namespace fs = std::filesystem;
  std::vector<CacheEntry> entries;
  if (!fs::is_directory(folder)) return entries;
  for (const fs::directory_entry& file : fs::directory_iterator(folder)) {
    const std::string name = file.path().filename().string();
    if (!file.is_regular_file() || !written_to_the_cache(name)) continue;
    CacheEntry entry;
    entry.path = file.path();
    entry.bytes = file.file_size();
    entry.modified = file.last_write_time();
    if (name.ends_with(".part")) {
      entry.kind = "partial";
    } else if (name.starts_with("bed_")) {
      entry.kind = "bed";
    } else {
      entry.kind = "packing";
      try {
        entry.header = io::read_packing_header(entry.path.string());
      } catch (const Error&) {
        // An unreadable header is listed without its figures; `clear` removes the file all the same.
      }
    }
    entries.push_back(std::move(entry));
  }
  std::sort(entries.begin(), entries.end(), [](const CacheEntry& a, const CacheEntry& b) {
    return a.modified != b.modified ? a.modified > b.modified : a.path < b.path;
  });
  return entries;
}

}  // namespace pdamp::runs
