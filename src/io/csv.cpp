#include "io/csv.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "core/error.hpp"

namespace pdamp::io {

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns)
    : path_(path), n_columns_(columns.size()) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw Error(fmt::format("{}: cannot write", path));
  fmt::print(file_, "{}\n", fmt::join(columns, ","));
  std::fflush(file_);
}

CsvWriter::CsvWriter(const std::string& path, std::size_t n_columns, std::uint64_t length)
    : path_(path), n_columns_(n_columns) {
  std::error_code error;
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  if (error || size < length)
    throw Error(fmt::format("{}: {} than when the checkpoint was written ({} bytes); the run cannot go on",
                            path, error ? "missing or unreadable, and so shorter" : "shorter", length));
  std::filesystem::resize_file(path, length);
  file_ = std::fopen(path.c_str(), "a");
  if (file_ == nullptr) throw Error(fmt::format("{}: cannot write", path));
}

std::uint64_t CsvWriter::length() const {
  const long at = std::ftell(file_);
  if (at < 0) throw Error(fmt::format("{}: cannot tell its length", path_));
  return static_cast<std::uint64_t>(at);
}

CsvWriter::~CsvWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void CsvWriter::row(const std::vector<double>& values) {
  if (values.size() != n_columns_) {
    throw Error(fmt::format("{}: row of {} values for {} columns", path_, values.size(), n_columns_));
  }
  std::string line;
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (k) line += ',';
    line += fmt::format("{}", values[k]);  // shortest form that reads back exactly
  }
  line += '\n';
  std::fputs(line.c_str(), file_);
  std::fflush(file_);
}

}  // namespace pdamp::io
