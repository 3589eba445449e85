#pragma once
// CSV time series: a header line, then one row per sample, written with full precision and flushed per row so
// that a running or interrupted case can be inspected.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace pdamp::io {

class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::vector<std::string>& columns);
  /// Goes on with a file written by an earlier process (a run resumed from a checkpoint): the file is cut
  /// back to `length` bytes, its length when the checkpoint was written, and rows are appended from there.
  CsvWriter(const std::string& path, std::size_t n_columns, std::uint64_t length);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  void row(const std::vector<double>& values);
  std::size_t n_columns() const { return n_columns_; }
  /// The file's length now [bytes] (every row is flushed).
  std::uint64_t length() const;

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  std::size_t n_columns_ = 0;
};

}  // namespace pdamp::io
