#include "io/csv_reader.hpp"

#include <fmt/format.h>

#include <charconv>
#include <fstream>

#include "core/error.hpp"

namespace pdamp::io {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = line.find(',', begin);
    std::string field = line.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    const std::size_t first = field.find_first_not_of(" \t\r");
    const std::size_t last = field.find_last_not_of(" \t\r");
    fields.push_back(first == std::string::npos ? "" : field.substr(first, last - first + 1));
    if (end == std::string::npos) return fields;
    begin = end + 1;
  }
}

bool skipped(const std::string& line) {
  const std::size_t first = line.find_first_not_of(" \t\r");
  return first == std::string::npos || line[first] == '#';
}

}  // namespace

const std::vector<double>& CsvTable::column(const std::string& name) const {
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (columns[k] == name) return values[k];
  }
  fail("{}: no column '{}'; available: {}", file, name, fmt::join(columns, ", "));
}

CsvTable read_csv_table(const std::string& path) {
  std::ifstream in(path);
  PDAMP_REQUIRE(in.good(), "{}: cannot open", path);
  CsvTable table;
  table.file = path;
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (skipped(line)) continue;
    if (table.columns.empty()) {
      table.columns = split(line);
      table.values.resize(table.columns.size());
      continue;
    }
    const std::vector<std::string> fields = split(line);
    PDAMP_REQUIRE(fields.size() == table.columns.size(), "{}: line {}: {} values for {} columns", path,
                  line_number, fields.size(), table.columns.size());
    for (std::size_t k = 0; k < fields.size(); ++k) {
      double value = 0.0;
      const char* end = fields[k].data() + fields[k].size();
      const auto [ptr, ec] = std::from_chars(fields[k].data(), end, value);
      PDAMP_REQUIRE(ec == std::errc() && ptr == end && !fields[k].empty(),
                    "{}: line {}, column '{}': '{}' is not a number", path, line_number, table.columns[k],
                    fields[k]);
      table.values[k].push_back(value);
    }
  }
  PDAMP_REQUIRE(!table.columns.empty(), "{}: empty, expected a header line of column names", path);
  return table;
}

}  // namespace pdamp::io
