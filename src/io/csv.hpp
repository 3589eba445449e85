#pragma once
// CSV time series: a header line, then one row per sample, written with full precision and flushed per row so
// that a running or interrupted case can be inspected.
#include <cstdio>
#include <string>
#include <vector>

namespace pdamp::io {

class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::vector<std::string>& columns);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  void row(const std::vector<double>& values);
  std::size_t n_columns() const { return n_columns_; }

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  std::size_t n_columns_ = 0;
};

}  // namespace pdamp::io
