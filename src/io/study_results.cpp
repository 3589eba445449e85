#include "io/study_results.hpp"

#include "io/record_path.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace pdamp::io {
namespace {

namespace fs = std::filesystem;

/// summary.json as a tree: JSON is YAML, so yaml-cpp reads it. Null when missing or unreadable.
YAML::Node load_summary(const std::string& file) {
  if (!fs::is_regular_file(file)) return YAML::Node();
  try {
    YAML::Node root = YAML::LoadFile(file);
    return root.IsMap() ? root : YAML::Node();
  } catch (const YAML::Exception&) {
    return YAML::Node();
  }
}

/// The value at a dotted key path in summary.json (nested objects), as text; empty when missing.
std::string summary_value(const YAML::Node& summary, const std::string& key) {
  YAML::Node node = summary;
  std::size_t pos = 0;
  while (pos <= key.size()) {
    const std::size_t dot = std::min(key.find('.', pos), key.size());
    if (!node.IsMap()) return "";
    const YAML::Node& current = node;  // the const operator[] never adds the key it looks for
    const YAML::Node next = current[key.substr(pos, dot - pos)];
    if (!next) return "";
    node.reset(next);
    pos = dot + 1;
  }
  return value_text(node);
}

std::optional<double> as_number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

/// Text in a Markdown table cell, as written.
std::string md_text(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

/// A result in a Markdown table cell: numbers to 4 digits.
std::string md_cell(const std::string& text) {
  if (const std::optional<double> v = as_number(text)) return fmt::format("{:.4g}", *v);
  return md_text(text);
}

std::string md_row(const std::vector<std::string>& cells) {
  return fmt::format("| {} |\n", fmt::join(cells, " | "));
}

std::string md_rule(std::size_t n) {
  return md_row(std::vector<std::string>(n, "---"));
}

/// The collected keys study.md shows: the damping ratios and the frequency when collected, else all.
std::vector<std::size_t> markdown_columns(const StudyConfig& config) {
  std::vector<std::size_t> columns;
  for (std::size_t k = 0; k < config.collect.size(); ++k) {
    const std::string& name = config.collect[k];
    if (name.rfind("zeta", 0) == 0 || name == "frequency_hz") columns.push_back(k);
  }
  if (columns.empty()) {
    for (std::size_t k = 0; k < config.collect.size(); ++k) {
      if (config.collect[k] != "status") columns.push_back(k);
    }
  }
  return columns;
}

}  // namespace

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::optional<std::string> summary_status(const std::string& summary_json) {
  const YAML::Node summary = load_summary(summary_json);
  if (!summary || !summary["status"] || !summary["status"].IsScalar()) return std::nullopt;
  return summary["status"].Scalar();
}

std::optional<double> csv_column_peak(const std::string& csv_file, const std::string& column) {
  std::ifstream in(csv_file);
  std::string line;
  if (!in || !std::getline(in, line)) return std::nullopt;
  std::size_t index = 0;
  bool found = false;
  {
    std::stringstream header(line);
    std::string name;
    for (std::size_t k = 0; std::getline(header, name, ','); ++k) {
      if (name == column) {
        index = k;
        found = true;
        break;
      }
    }
  }
  if (!found) return std::nullopt;
  double peak = 0.0;
  std::size_t n_rows = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream row(line);
    std::string cell;
    for (std::size_t k = 0; k <= index; ++k) {
      if (!std::getline(row, cell, ',')) return std::nullopt;
    }
    const std::optional<double> v = as_number(cell);
    if (!v) return std::nullopt;
    peak = std::max(peak, std::abs(*v));
    ++n_rows;
  }
  if (n_rows == 0) return std::nullopt;
  return peak;
}

VariantResult collect_variant(const StudyConfig& config, const std::string& variant_dir,
                              const std::string& fallback_status) {
  VariantResult result;
  const YAML::Node summary = load_summary((fs::path(variant_dir) / "summary.json").string());
  const std::string monitor = (fs::path(variant_dir) / "monitor.csv").string();
  result.has_monitor = fs::is_regular_file(monitor);
  result.status = summary ? summary_value(summary, "status") : "";
  if (result.status.empty()) result.status = fallback_status;
  const std::string peak_prefix = kMonitorPeakPrefix;
  for (const std::string& key : config.collect) {
    std::string value;
    if (key.rfind(peak_prefix, 0) == 0) {
      if (const std::optional<double> peak = csv_column_peak(monitor, key.substr(peak_prefix.size())))
        value = fmt::format("{:.10g}", *peak);
    } else if (key == "status") {
      value = result.status;
    } else if (summary) {
      value = summary_value(summary, key);
    }
    result.collected.push_back(value);
  }
  return result;
}

std::string study_csv(const StudyConfig& config, const std::vector<VariantResult>& results) {
  std::vector<std::string> header{"label"};
  header.insert(header.end(), config.varied_keys.begin(), config.varied_keys.end());
  const bool seeds = !config.seed_key.empty();
  if (seeds) header.push_back("seed");
  header.insert(header.end(), config.collect.begin(), config.collect.end());
  std::string out;
  const auto add_row = [&out](const std::vector<std::string>& cells) {
    std::vector<std::string> fields;
    for (const std::string& cell : cells) fields.push_back(csv_field(cell));
    out += fmt::format("{}\n", fmt::join(fields, ","));
  };
  add_row(header);
  for (std::size_t v = 0; v < config.variants.size(); ++v) {
    const StudyVariant& variant = config.variants[v];
    std::vector<std::string> row{variant.label};
    row.insert(row.end(), variant.values.begin(), variant.values.end());
    if (seeds) row.push_back(variant.seed ? fmt::format("{}", *variant.seed) : "");
    row.insert(row.end(), results[v].collected.begin(), results[v].collected.end());
    add_row(row);
  }
  return out;
}

std::string study_markdown(const StudyConfig& config, const std::vector<VariantResult>& results,
                           const std::string& record_dir) {
  const std::vector<std::size_t> columns = markdown_columns(config);
  const bool seeds = !config.seed_key.empty();
  const std::size_t n_ok = static_cast<std::size_t>(
      std::count_if(results.begin(), results.end(), [](const VariantResult& r) { return r.status == "ok"; }));
  std::string out = fmt::format(
      "# Study {}\n\nBase case `{}` ({}), {} variants, {} ok.\n\n", path_in_record(config.file, record_dir),
      path_in_record(config.base_file, record_dir), config.base_kind, config.variants.size(), n_ok);

  std::vector<std::string> header{"label"};
  header.insert(header.end(), config.varied_keys.begin(), config.varied_keys.end());
  if (seeds) header.push_back("seed");
  for (std::size_t c : columns) header.push_back(config.collect[c]);
  header.push_back("status");
  out += md_row(header) + md_rule(header.size());
  for (std::size_t v = 0; v < config.variants.size(); ++v) {
    const StudyVariant& variant = config.variants[v];
    std::vector<std::string> row{variant.label};
    for (const std::string& value : variant.values) row.push_back(md_text(value));
    if (seeds) row.push_back(variant.seed ? fmt::format("{}", *variant.seed) : "");
    for (std::size_t c : columns) row.push_back(md_cell(results[v].collected[c]));
    row.push_back(md_cell(results[v].status));
    out += md_row(row);
  }
  if (!seeds) return out;

  // Over seeds: the variants that share all varied values form one group, in order of first appearance.
  std::vector<std::vector<std::string>> group_values;
  std::vector<std::vector<std::size_t>> group_members;
  for (std::size_t v = 0; v < config.variants.size(); ++v) {
    const auto at = std::find(group_values.begin(), group_values.end(), config.variants[v].values);
    if (at == group_values.end()) {
      group_values.push_back(config.variants[v].values);
      group_members.push_back({v});
    } else {
      group_members[static_cast<std::size_t>(at - group_values.begin())].push_back(v);
    }
  }
  out += "\n## Over seeds: mean (min to max) of the variants with status ok\n\n";
  std::vector<std::string> seed_header(config.varied_keys.begin(), config.varied_keys.end());
  seed_header.push_back("n ok");
  for (std::size_t c : columns) seed_header.push_back(config.collect[c]);
  out += md_row(seed_header) + md_rule(seed_header.size());
  for (std::size_t g = 0; g < group_values.size(); ++g) {
    std::vector<std::string> row;
    for (const std::string& value : group_values[g]) row.push_back(md_text(value));
    std::size_t n_group_ok = 0;
    for (std::size_t v : group_members[g]) n_group_ok += results[v].status == "ok";
    row.push_back(fmt::format("{}/{}", n_group_ok, group_members[g].size()));
    for (std::size_t c : columns) {
      std::vector<double> values;
      for (std::size_t v : group_members[g]) {
        if (results[v].status != "ok") continue;
        if (const std::optional<double> x = as_number(results[v].collected[c])) values.push_back(*x);
      }
      if (values.empty()) {
        row.push_back("");
        continue;
      }
      double sum = 0.0;
      for (double x : values) sum += x;
      const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
      row.push_back(fmt::format("{:.4g} ({:.4g} to {:.4g})", sum / values.size(), *lo, *hi));
    }
    out += md_row(row);
  }
  return out;
}

}  // namespace pdamp::io
