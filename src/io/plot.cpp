#include "io/plot.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>

namespace pdamp::io {

std::string scripts_directory(const std::string& source_dir) {
  if (const char* env = std::getenv("PDAMP_SCRIPTS")) return env;
  return (std::filesystem::path(source_dir) / "scripts").string();
}

bool run_plot_script(const std::string& script, const std::string& arguments) {
  if (!std::filesystem::exists(script)) {
    fmt::print(stderr, "pdamp: plot skipped, {} not found\n", script);
    return false;
  }
  // Debian's interpreter has python3-matplotlib; prefer it over another python3 earlier on PATH.
  const char* python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string command = fmt::format("{} '{}' {} 2>&1", python, script, arguments);
  const int status = std::system(command.c_str());
  if (status != 0) {
    fmt::print(stderr, "pdamp: plot skipped, '{}' exited with status {}\n", command, status);
    return false;
  }
  return true;
}

}  // namespace pdamp::io
