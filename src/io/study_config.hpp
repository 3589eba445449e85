#pragma once
// The YAML input of a parameter study (`kind: study`): a base case, the key paths varied in it and their
// values, how they combine, seeds, labels, the summary keys to tabulate and the plots. Reading it validates
// every key and expands the study into its variants, each a complete case file of its own. docs/study.md
// describes every key.
//
// Generic over the case kind: a varied key is any key path present in the base case, its values only have to
// have the type of the value they replace; `pdamp check` of each variant (done by the command) validates the
// rest with the case's own rules.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace pdamp::io {

/// One step of a key path: a mapping key, or an index into a sequence.
struct KeyStep {
  std::string key;        ///< empty for an index step
  std::size_t index = 0;  ///< for an index step
  bool is_index() const { return key.empty(); }
};

/// `loads[0].pressure` -> {loads, [0], pressure}. Throws for an empty step or a malformed index.
std::vector<KeyStep> parse_key_path(const std::string& path);

/// The prefix that statistics measured from monitor.csv carry in `collect`: `monitor.peak_ux` is max |ux|.
inline constexpr const char* kMonitorPeakPrefix = "monitor.peak_";

/// The summary.json keys tabulated when the study names none.
const std::vector<std::string>& default_collect_keys();

struct StudyPlotOptions {
  std::string x;                    ///< varied key path, or collected key, on the x axis of the trend plot
  std::vector<std::string> more_x;  ///< further x axes (collected keys): one more trend plot each
  std::vector<std::string> y;       ///< collected keys plotted against x
  std::string component = "ux";     ///< monitor.csv column of the decay plot
};

/// One point of the study: a complete case file and where its values came from.
struct StudyVariant {
  std::string label;                ///< also its folder name: variants/<label>
  std::vector<std::string> values;  ///< the varied values as text, in the order of StudyConfig::varied_keys
  std::optional<std::int64_t> seed;
  std::string case_text;  ///< the YAML written to variants/<label>/case.yaml
};

struct StudyConfig {
  std::string file;       ///< the study file as given
  std::string base_file;  ///< absolute path of the base case
  std::string base_kind;  ///< the base case's `kind`
  std::vector<std::string> varied_keys;
  std::string combine = "product";
  std::string seed_key;  ///< empty without seeds
  std::vector<std::string> collect;
  StudyPlotOptions plot;
  std::vector<StudyVariant> variants;
  YAML::Node resolved;  ///< the study with defaults filled in, for study.resolved.yaml
  /// `prepare:`: a packing case (absolute path) that the study prepares once, into <out>/packings, before its
  /// variants run; `{prepared}` in their values names that folder. Empty without.
  std::string prepare_file;
};

/// The placeholder of the prepared packings' folder in a study's values.
inline constexpr const char* kPreparedPlaceholder = "{prepared}";

/// Reads and validates a study and expands it into variants. `study_file` and `base_file` only name the files
/// (for messages and for resolving relative paths); the trees are given. The variants' files are named
/// relative to their folders in `variants_dir` (docs/workflow.md, "Paths in records"), or absolute when it is
/// empty.
StudyConfig read_study(const YAML::Node& study, const std::string& study_file, const YAML::Node& base,
                       const std::string& base_file, const std::string& variants_dir = "");

/// Loads the study file and its base case, then read_study().
StudyConfig read_study_file(const std::string& study_file, const std::string& variants_dir = "");

/// A YAML value as one line of text: the scalar as written, or a flow sequence or mapping.
std::string value_text(const YAML::Node& value);

/// Whether two case files say the same, so that a study does not redo a finished run (a preparation of half
/// an hour) after an edit that changed nothing: equal trees, whatever the comments, layout (flow or block),
/// key order and number spelling (0.1, 0.10 and 1.0e-1 are one value). Scalars compare as numbers where both
/// read as numbers, otherwise as text. Text that does not parse compares byte for byte.
bool same_case_text(const std::string& a, const std::string& b);

}  // namespace pdamp::io
