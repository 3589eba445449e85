#include "io/output_path.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <system_error>

#include "core/error.hpp"

namespace pdamp::io {

void check_output_folder(const std::filesystem::path& folder, const std::string& option,
                         const std::filesystem::path& as_given) {
  namespace fs = std::filesystem;
  const fs::path checked = folder.empty() ? fs::path(".") : folder;
  const fs::path given = as_given.empty() ? checked : as_given;
  fs::path existing = fs::absolute(checked).lexically_normal();
  std::error_code ec;
  while (!fs::exists(existing, ec) && existing.has_parent_path() && existing != existing.parent_path())
    existing = existing.parent_path();
  if (!fs::is_directory(existing, ec)) {
    throw Error(fmt::format("{} {}: {} is a file, not a folder, so nothing can be written under it", option,
                            given.string(), existing.string()));
  }
  // A probe folder says more than the permission bits: it also meets read-only mounts and root's limits.
  const fs::path probe = existing / fmt::format(".pdamp_write_probe_{}", ::getpid());
  if (!fs::create_directory(probe, ec) && ec) {
    throw Error(fmt::format("{} {}: cannot write in {} ({})", option, given.string(), existing.string(),
                            ec.message()));
  }
  fs::remove(probe, ec);
}

}  // namespace pdamp::io
