#pragma once
// Paths as the records of a run store them (summary.json, a study's case files and tables;
// docs/workflow.md, "Paths in records").

#include <filesystem>
#include <string>
#include <vector>

namespace pdamp::io {

/// `path` relative to `record_dir`, the folder of the record that names it: a record committed or moved
/// with the files it names still finds them, and it holds nothing of the machine that wrote it. An empty
/// path stays empty.
inline std::string path_in_record(const std::filesystem::path& path,
                                  const std::filesystem::path& record_dir) {
  namespace fs = std::filesystem;
  if (path.empty()) return {};
  const fs::path from = fs::absolute(record_dir.empty() ? fs::path(".") : record_dir).lexically_normal();
  const fs::path relative = fs::absolute(path).lexically_normal().lexically_relative(from);
  return relative.empty() ? path.string() : relative.string();
}

inline std::vector<std::string> paths_in_record(const std::vector<std::string>& paths,
                                                const std::filesystem::path& record_dir) {
  std::vector<std::string> out;
  out.reserve(paths.size());
  for (const std::string& p : paths) out.push_back(path_in_record(p, record_dir));
  return out;
}

}  // namespace pdamp::io
