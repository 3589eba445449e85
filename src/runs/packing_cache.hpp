#pragma once
// The packing cache: one folder per user where damper runs keep the packings they prepare at run time
// (packing.prepare) and the beds of depositions at their own stiffness (docs/workflow.md, "The packing
// cache"). Every run, `pdamp modes` and every study variant read and write the same folder, so a packing is
// prepared once, whatever --out says.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scenario/packing_preparation.hpp"

namespace pdamp::runs {

/// The cache's folder: $PDAMP_PACKING_CACHE, else $XDG_CACHE_HOME/pdamp/packings, else
/// $HOME/.cache/pdamp/packings (the XDG base-directory rule). Relative values are taken from the working
/// folder, as a shell would. Throws pdamp::Error, naming the variables, when none of them is set.
std::filesystem::path packing_cache();

/// One file of the cache.
struct CacheEntry {
  std::filesystem::path path;
  std::string kind;  ///< "packing", "bed" or "partial"
  std::uintmax_t bytes = 0;
  std::filesystem::file_time_type modified;
  /// A packing's header (target and achieved Phi, D50, seed, particles); nothing for beds, partial files and
  /// a packing whose header cannot be read.
  std::optional<scenario::PreparedPacking> header;
};

/// The cache's files pdamp wrote (packing_<hash>.csv, bed_<hash>.bin, and the <name>.<pid>.part a killed
/// preparation leaves), newest first; none when the folder does not exist. `pdamp cache clear` removes these
/// and nothing else.
std::vector<CacheEntry> cache_entries(const std::filesystem::path& folder);

}  // namespace pdamp::runs
