#pragma once
// Reading back numeric CSV time series (monitor.csv, energy.csv, ...): a header line of column names, then
// one row of numbers per sample. Blank lines and lines starting with '#' are skipped.
#include <string>
#include <vector>

namespace pdamp::io {

struct CsvTable {
  std::string file;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values;  ///< values[column][row]

  std::size_t n_rows() const { return values.empty() ? 0 : values.front().size(); }
  /// The column named `name`; an error names the file and lists the columns there are.
  const std::vector<double>& column(const std::string& name) const;
};

/// Reads the whole file; errors name the file, line and column: "monitor.csv: line 7, column 'ux': 'a' is
/// not a number".
CsvTable read_csv_table(const std::string& path);

}  // namespace pdamp::io
