#pragma once
// Validating access to a YAML configuration. A MapReader reads one mapping: every query names the key, its
// expected type and its check; finish() then rejects keys nobody asked for and lists the ones allowed there.
// Messages carry the full key path, the value and what was expected, e.g.
//   powder.friction: -0.1, must be >= 0
// Every value read, given or defaulted, is recorded in a resolved tree, which becomes config.resolved.yaml.
#include <yaml-cpp/yaml.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/vec3.hpp"

namespace pdamp::io {

/// A check on a number: returns an empty string when the value is acceptable, else what was expected.
using NumberCheck = std::function<std::string(double)>;
NumberCheck at_least(double bound);          ///< value >= bound
NumberCheck greater_than(double bound);      ///< value > bound
NumberCheck in_range(double lo, double hi);  ///< lo <= value <= hi

class MapReader {
 public:
  /// `node` must be a mapping (or null, read as empty); `path` is its dotted key path ("" at the top).
  MapReader(const YAML::Node& node, std::string path, YAML::Node resolved);

  bool has(const std::string& key) const;
  std::string path_of(const std::string& key) const;

  double number(const std::string& key, const NumberCheck& check = {});
  double number(const std::string& key, double fallback, const NumberCheck& check = {});
  std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t min_value);
  bool boolean(const std::string& key, bool fallback);
  std::string text(const std::string& key);
  std::string text(const std::string& key, const std::string& fallback);
  /// One of the listed words.
  std::string choice(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& allowed);
  Vec3 vec3(const std::string& key);
  Vec3 vec3(const std::string& key, Vec3 fallback);
  std::vector<double> numbers(const std::string& key);
  std::vector<Vec3> vec3_list(const std::string& key);
  std::vector<std::int64_t> integers(const std::string& key);

  /// A nested mapping; required, or empty when absent and `required` is false.
  MapReader map(const std::string& key, bool required = true);
  /// A sequence of mappings.
  std::vector<MapReader> map_list(const std::string& key);

  /// Marks a key as known without reading it (handled elsewhere).
  void allow(const std::string& key);
  /// Writes `value` as the key's resolved value (a file name made absolute, a curve read from its file), so
  /// that config.resolved.yaml runs again as it ran (docs/input.md, "The record of a run").
  void record(const std::string& key, const YAML::Node& value);
  /// Leaves the key out of the resolved keys (a default that means "the same as another key").
  void forget(const std::string& key);
  /// Throws for keys that were present but never queried, listing the queried ones.
  void finish() const;

  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }

 private:
  std::optional<YAML::Node> find(const std::string& key) const;
  std::string shown(const YAML::Node& value) const;
  /// "missing, expected <expected>", and the key of this mapping that looks like a misspelling of `key` (an
  /// edit distance of at most two), if there is one: "unknown key 'fricton' beside it (did you mean
  /// 'friction'?)".
  std::string missing(const std::string& key, const std::string& expected) const;
  double as_number(const std::string& key, const YAML::Node& value) const;

  YAML::Node node_;
  std::string path_;
  YAML::Node resolved_;
  std::vector<std::string> known_;
};

/// Loads a YAML file; syntax errors name the file, line and column.
YAML::Node load_yaml_file(const std::string& file);

/// The case's `kind` (dem, structure, damper, packing or study); an error names the file.
std::string case_kind(const YAML::Node& root, const std::string& file);

/// Reads `kind` of a case run by `pdamp run` (dem, structure or damper) and fails unless it is `wanted`:
/// "kind: 'dem' is not <what>", e.g. what = "a damper case".
void expect_kind(MapReader& top, const std::string& wanted, const std::string& what);

/// Writes a tree as YAML with 12 significant digits (config.resolved.yaml).
void write_yaml_file(const std::string& path, const YAML::Node& tree);

}  // namespace pdamp::io
