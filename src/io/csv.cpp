#include "io/csv.hpp"

#include <fmt/format.h>

#include "core/error.hpp"

namespace pdamp::io {

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns)
    : path_(path), n_columns_(columns.size()) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw Error(fmt::format("{}: cannot write", path));
  fmt::print(file_, "{}\n", fmt::join(columns, ","));
  std::fflush(file_);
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
