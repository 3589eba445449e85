// `pdamp cache list` and `pdamp cache clear`: what the packing cache holds and how large it is, and its
// removal (docs/workflow.md, "The packing cache").
#include <fmt/format.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <string>

#include "app/commands.hpp"
#include "runs/packing_cache.hpp"

namespace pdamp::app {
namespace {

std::string megabytes(std::uintmax_t bytes) {
  return fmt::format("{:.1f} MB", bytes / 1.0e6);
}

std::string local_time(std::filesystem::file_time_type when) {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::file_clock::to_sys(when));
  std::tm parts{};
  localtime_r(&t, &parts);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M", &parts);
  return text;
}

/// What a cached file is, in words.
std::string described(const runs::CacheEntry& entry) {
  if (entry.kind == "bed") return "a deposited bed (a deposition at its own stiffness, docs/prepare.md)";
  if (entry.kind == "partial") return "left by a preparation that did not finish";
  if (!entry.header) return "a packing whose header cannot be read";
  const scenario::PreparedPacking& p = *entry.header;
  return fmt::format("{} particles, D50 {:g} mm, Phi {:.4f} (target {:g}), seed {}", p.n_particles,
                     p.params.distribution.d50 * 1e3, p.packing_density, p.params.packing_density,
                     p.params.seed);
}

int list_cache() {
  const std::filesystem::path folder = runs::packing_cache();
  const std::vector<runs::CacheEntry> entries = runs::cache_entries(folder);
  fmt::print("packing cache: {}\n", folder.string());
  std::uintmax_t total = 0;
  for (const runs::CacheEntry& entry : entries) {
    fmt::print("  {}  {:>9}  {}  {}\n", entry.path.filename().string(), megabytes(entry.bytes),
               local_time(entry.modified), described(entry));
    total += entry.bytes;
  }
  fmt::print("{} file{}, {}\n", entries.size(), entries.size() == 1 ? "" : "s", megabytes(total));
  return 0;
}

int clear_cache() {
  const std::filesystem::path folder = runs::packing_cache();
  std::uintmax_t total = 0;
  std::size_t removed = 0;
  for (const runs::CacheEntry& entry : runs::cache_entries(folder)) {
    std::filesystem::remove(entry.path);
    total += entry.bytes;
    ++removed;
  }
  fmt::print("pdamp cache clear: removed {} file{} ({}) from {}\n", removed, removed == 1 ? "" : "s",
             megabytes(total), folder.string());
  return 0;
}

}  // namespace

void add_cache_command(CLI::App& app, Action& action) {
  CLI::App* cache = app.add_subcommand(
      "cache",
      "The packing cache, where damper runs keep the packings they prepare: $PDAMP_PACKING_CACHE, else "
      "$XDG_CACHE_HOME/pdamp/packings, else ~/.cache/pdamp/packings");
  cache->require_subcommand(1);
  CLI::App* list = cache->add_subcommand("list", "The cached packings and beds: size, date, what they are");
  list->callback([&action] { action = [] { return list_cache(); }; });
  CLI::App* clear = cache->add_subcommand(
      "clear", "Remove the cached packings and beds (only the files pdamp writes there)");
  clear->callback([&action] { action = [] { return clear_cache(); }; });
}

}  // namespace pdamp::app
