#pragma once
// The tables of a study: what each variant's folder holds (summary.json values, monitor.csv statistics),
// gathered into study.csv (one row per variant) and study.md (the damping ratios as Markdown tables, with
// mean, min and max over seeds when the study has seeds).
#include <optional>
#include <string>
#include <vector>

#include "io/study_config.hpp"

namespace pdamp::io {

/// The collected values of one variant.
struct VariantResult {
  std::string status;                  ///< summary.json's status; the fallback when it has none
  std::vector<std::string> collected;  ///< one per StudyConfig::collect; empty when missing
  bool has_monitor = false;            ///< the folder has a monitor.csv
};

/// summary.json's "status", or nullopt when the file is missing or unreadable.
std::optional<std::string> summary_status(const std::string& summary_json);

/// Largest |value| of `column` in a CSV file with a header line; nullopt when the file, the column or any row
/// is missing.
std::optional<double> csv_column_peak(const std::string& csv_file, const std::string& column);

/// Reads variant_dir/summary.json and variant_dir/monitor.csv. `fallback_status` stands in for the status
/// when summary.json is missing (a run that failed before it wrote one).
VariantResult collect_variant(const StudyConfig& config, const std::string& variant_dir,
                              const std::string& fallback_status);

/// study.csv: label, the varied keys, seed (with seeds), then the collected keys; one row per variant.
std::string study_csv(const StudyConfig& config, const std::vector<VariantResult>& results);

/// study.md: a Markdown table of the damping ratios (or of every collected key when none is a zeta) per
/// variant, and with seeds their mean (min to max) per combination of varied values.
/// The files it names are relative to `record_dir`, the study's folder (docs/workflow.md, "Paths in
/// records").
std::string study_markdown(const StudyConfig& config, const std::vector<VariantResult>& results,
                           const std::string& record_dir = ".");

/// A CSV field, quoted when it holds a comma, quote or line break.
std::string csv_field(const std::string& text);

}  // namespace pdamp::io
