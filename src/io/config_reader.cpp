#include "io/config_reader.hpp"

#include <fmt/format.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "io/json.hpp"

namespace pdamp::io {

NumberCheck at_least(double bound) {
  return [bound](double v) { return v >= bound ? std::string() : fmt::format("must be >= {}", bound); };
}
NumberCheck greater_than(double bound) {
  return [bound](double v) { return v > bound ? std::string() : fmt::format("must be > {}", bound); };
}
NumberCheck in_range(double lo, double hi) {
  return [lo, hi](double v) {
    return (v >= lo && v <= hi) ? std::string() : fmt::format("must be in [{}, {}]", lo, hi);
  };
}

MapReader::MapReader(const YAML::Node& node, std::string path, YAML::Node resolved)
    : node_(node), path_(std::move(path)), resolved_(resolved) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    throw Error(fmt::format("{}: {}, expected a mapping of keys to values",
                            path_.empty() ? "(top level)" : path_, shown(node_)));
  }
}

std::string MapReader::path_of(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

std::optional<YAML::Node> MapReader::find(const std::string& key) const {
  if (!node_ || !node_.IsMap()) return std::nullopt;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (it->first.Scalar() == key) return YAML::Node(it->second);
  }
  return std::nullopt;
}

bool MapReader::has(const std::string& key) const {
  const std::optional<YAML::Node> value = find(key);
  return value.has_value() && !value->IsNull();
}

void MapReader::fail(const std::string& key, const std::string& message) const {
  throw Error(fmt::format("{}: {}", path_of(key), message));
}

std::string MapReader::shown(const YAML::Node& value) const {
  if (value.IsScalar()) return value.Scalar().empty() ? "''" : value.Scalar();
  if (value.IsSequence()) return "a list";
  if (value.IsMap()) return "a mapping";
  return "nothing";
}

namespace {

/// The edit distance of a and b: insertions, deletions, substitutions and swaps of two neighbouring letters
/// (the optimal string alignment distance).
std::size_t edit_distance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      d[i][j] =
          std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

/// Of `candidates`, the one nearest to `key` that one could mistype for it (at most two edits apart, and
/// fewer than half the shorter's length), or empty.
std::string nearest_key(const std::string& key, const std::vector<std::string>& candidates) {
  std::string nearest;
  std::size_t best = 0;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(key, c);
    if (c == key || d > 2 || 2 * d >= std::min(key.size(), c.size())) continue;
    if (nearest.empty() || d < best) nearest = c, best = d;
  }
  return nearest;
}

}  // namespace

std::string MapReader::missing(const std::string& key, const std::string& expected) const {
  std::string text = "missing, expected " + expected;
  if (!node_ || !node_.IsMap()) return text;
  std::vector<std::string> given;
  for (auto it = node_.begin(); it != node_.end(); ++it) given.push_back(it->first.Scalar());
  const std::string typo = nearest_key(key, given);
  if (typo.empty()) return text;
  return text + fmt::format("; unknown key '{}' beside it (did you mean '{}'?)", typo, key);
}

void MapReader::allow(const std::string& key) {
  known_.push_back(key);
}

void MapReader::record(const std::string& key, const YAML::Node& value) {
  resolved_[key] = value;
}

void MapReader::forget(const std::string& key) {
  resolved_.remove(key);
}

double MapReader::as_number(const std::string& key, const YAML::Node& value) const {
  if (!value.IsScalar()) fail(key, fmt::format("{}, expected a number", shown(value)));
  double v = 0.0;
  try {
    v = value.as<double>();
  } catch (const YAML::Exception&) {
    fail(key, fmt::format("'{}', expected a number", value.Scalar()));
  }
  if (!std::isfinite(v)) fail(key, fmt::format("{}, expected a finite number", value.Scalar()));
  return v;
}

double MapReader::number(const std::string& key, const NumberCheck& check) {
  known_.push_back(key);
  const std::optional<YAML::Node> value = find(key);
  if (!value || value->IsNull()) fail(key, missing(key, "a number"));
  const double v = as_number(key, *value);
  if (check) {
    const std::string problem = check(v);
    if (!problem.empty()) fail(key, fmt::format("{}, {}", value->Scalar(), problem));
  }
  resolved_[key] = v;
  return v;
}

double MapReader::number(const std::string& key, double fallback, const NumberCheck& check) {
  if (!has(key)) {
    known_.push_back(key);
    resolved_[key] = fallback;
    return fallback;
  }
  return number(key, check);
}

std::int64_t MapReader::integer(const std::string& key, std::int64_t fallback, std::int64_t min_value) {
  known_.push_back(key);
  const std::optional<YAML::Node> value = find(key);
  std::int64_t v = fallback;
  if (value.has_value() && !value->IsNull()) {
    if (!value->IsScalar()) fail(key, fmt::format("{}, expected an integer", shown(*value)));
    try {
      v = value->as<std::int64_t>();
    } catch (const YAML::Exception&) {
      fail(key, fmt::format("'{}', expected an integer", value->Scalar()));
    }
    if (v < min_value) fail(key, fmt::format("{}, must be >= {}", v, min_value));
  }
  resolved_[key] = v;
  return v;
}

bool MapReader::boolean(const std::string& key, bool fallback) {
  known_.push_back(key);
  const std::optional<YAML::Node> value = find(key);
  bool v = fallback;
  if (value.has_value() && !value->IsNull()) {
    try {
      v = value->as<bool>();
    } catch (const YAML::Exception&) {
      fail(key, fmt::format("'{}', expected true or false", shown(*value)));
    }
  }
  resolved_[key] = v;
  return v;
}

std::string MapReader::text(const std::string& key) {
  known_.push_back(key);
  const std::optional<YAML::Node> value = find(key);
  if (!value || value->IsNull()) fail(key, missing(key, "a text value"));
  if (!value->IsScalar()) fail(key, fmt::format("{}, expected a text value", shown(*value)));
  resolved_[key] = value->Scalar();
  return value->Scalar();
}

std::string MapReader::text(const std::string& key, const std::string& fallback) {
  if (!has(key)) {
    known_.push_back(key);
    resolved_[key] = fallback;
    return fallback;
  }
  return text(key);
}

std::string MapReader::choice(const std::string& key, const std::string& fallback,
                              const std::vector<std::string>& allowed) {
  const std::string v = fallback.empty() ? text(key) : text(key, fallback);
  if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
    fail(key, fmt::format("'{}', expected one of: {}", v, fmt::join(allowed, ", ")));
  }
  return v;
}

std::vector<double> MapReader::numbers(const std::string& key) {
  known_.push_back(key);
  const std::optional<YAML::Node> value = find(key);
  if (!value || value->IsNull()) fail(key, missing(key, "a list of numbers"));
  if (!value->IsSequence()) fail(key, fmt::format("{}, expected a list of numbers", shown(*value)));
  std::vector<double> out;
  for (std::size_t k = 0; k < value->size(); ++k)
    out.push_back(as_number(fmt::format("{}[{}]", key, k), (*value)[k]));
  resolved_[key] = out;
  return out;
}

std::vector<std::int64_t> MapReader::integers(const std::string& key) {
  known_.push_back(key);
  const std::optional<YAML::Node> value = find(key);
  std::vector<std::int64_t> out;
  if (!value || value->IsNull()) return out;
  if (!value->IsSequence()) fail(key, fmt::format("{}, expected a list of integers", shown(*value)));
  for (std::size_t k = 0; k < value->size(); ++k) {
    try {
      out.push_back((*value)[k].as<std::int64_t>());
    } catch (const YAML::Exception&) {
      fail(fmt::format("{}[{}]", key, k), fmt::format("{}, expected an integer", shown((*value)[k])));
    }
  }
  resolved_[key] = out;
  return out;
}

Vec3 MapReader::vec3(const std::string& key) {
  known_.push_back(key);
  const std::optional<YAML::Node> value = find(key);
  if (!value || value->IsNull()) fail(key, missing(key, "a list of 3 numbers [x, y, z]"));
  if (!value->IsSequence() || value->size() != 3) {
    fail(key, fmt::format("{}, expected a list of 3 numbers [x, y, z]",
                          value->IsSequence() ? fmt::format("a list of {}", value->size()) : shown(*value)));
  }
  Vec3 v;
  for (int k = 0; k < 3; ++k) v[k] = as_number(fmt::format("{}[{}]", key, k), (*value)[k]);
  resolved_[key] = std::vector<double>{v.x, v.y, v.z};
  return v;
}

Vec3 MapReader::vec3(const std::string& key, Vec3 fallback) {
  if (!has(key)) {
    known_.push_back(key);
    resolved_[key] = std::vector<double>{fallback.x, fallback.y, fallback.z};
    return fallback;
  }
  return vec3(key);
}

std::vector<Vec3> MapReader::vec3_list(const std::string& key) {
  known_.push_back(key);
  const std::optional<YAML::Node> value = find(key);
  if (!value || value->IsNull()) fail(key, missing(key, "a list of [x, y, z] triples"));
  if (!value->IsSequence()) fail(key, fmt::format("{}, expected a list of [x, y, z] triples", shown(*value)));
  std::vector<Vec3> out;
  for (std::size_t k = 0; k < value->size(); ++k) {
    const YAML::Node& item = (*value)[k];
    const std::string item_key = fmt::format("{}[{}]", key, k);
    if (!item.IsSequence() || item.size() != 3)
      fail(item_key, fmt::format("{}, expected [x, y, z]", shown(item)));
    Vec3 v;
    for (int c = 0; c < 3; ++c) v[c] = as_number(item_key, item[c]);
    out.push_back(v);
  }
  resolved_[key] = *value;
  return out;
}

MapReader MapReader::map(const std::string& key, bool required) {
  known_.push_back(key);
  const std::optional<YAML::Node> value = find(key);
  if (required && (!value || value->IsNull())) fail(key, missing(key, "a mapping"));
  YAML::Node child = resolved_[key];
  return MapReader(value ? *value : YAML::Node(), path_of(key), child);
}

std::vector<MapReader> MapReader::map_list(const std::string& key) {
  known_.push_back(key);
  const std::optional<YAML::Node> value = find(key);
  std::vector<MapReader> out;
  if (!value || value->IsNull()) return out;
  if (!value->IsSequence()) fail(key, fmt::format("{}, expected a list", shown(*value)));
  YAML::Node list = resolved_[key];
  for (std::size_t k = 0; k < value->size(); ++k) {
    YAML::Node item_resolved(YAML::NodeType::Map);
    list.push_back(item_resolved);
    out.emplace_back((*value)[k], fmt::format("{}[{}]", path_of(key), k), list[list.size() - 1]);
  }
  return out;
}

void MapReader::finish() const {
  if (!node_ || !node_.IsMap()) return;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (std::find(known_.begin(), known_.end(), key) == known_.end()) {
      std::vector<std::string> allowed = known_;
      std::sort(allowed.begin(), allowed.end());
      allowed.erase(std::unique(allowed.begin(), allowed.end()), allowed.end());
      const std::string nearest = nearest_key(key, allowed);
      const std::string hint = nearest.empty() ? "" : fmt::format(" (did you mean '{}'?)", nearest);
      throw Error(
          fmt::format("{}: unknown key; allowed here: {}{}", path_of(key), fmt::join(allowed, ", "), hint));
    }
  }
}

namespace {

/// Walks a YAML document's events and refuses a mapping that holds one key twice, which YAML::Load accepts,
/// keeping the first value (issue 13, item 6). Only scalar keys are compared; lines are 1-based.
class DuplicateKeyCheck : public YAML::EventHandler {
 public:
  explicit DuplicateKeyCheck(std::string file) : file_(std::move(file)) {}
  /// yaml-cpp 0.7 (Debian 12) neither consumes nor refuses a ',' where a document's node should begin: every
  /// HandleNextDocument() then yields one more empty document at the same place, forever (yaml-cpp issue
  /// 1040). A document that starts where the one before started is that loop.
  void OnDocumentStart(const YAML::Mark& mark) override {
    if (mark.pos == last_document_start_) {
      throw Error(fmt::format("{}:{}:{}: YAML syntax error: no value can start here (a stray ','?)", file_,
                              mark.line + 1, mark.column + 1));
    }
    last_document_start_ = mark.pos;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { node(mark, nullptr); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { node(mark, nullptr); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string& value) override {
    node(mark, &value);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    node(mark, nullptr);
    frames_.push_back(Frame{false});
  }
  void OnSequenceEnd() override { frames_.pop_back(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    node(mark, nullptr);
    frames_.push_back(Frame{true});
  }
  void OnMapEnd() override { frames_.pop_back(); }

 private:
  struct Frame {
    bool is_map = false;
    bool expecting_key = true;
    std::map<std::string, int> key_line;
  };
  /// A node begins: in a mapping it is a key or a value, in turn.
  void node(const YAML::Mark& mark, const std::string* scalar) {
    if (frames_.empty() || !frames_.back().is_map) return;
    Frame& map = frames_.back();
    const bool is_key = map.expecting_key;
    map.expecting_key = !map.expecting_key;
    if (!is_key || scalar == nullptr) return;
    const int line = mark.line + 1;
    const auto [seen, fresh] = map.key_line.emplace(*scalar, line);
    if (!fresh) {
      throw Error(
          fmt::format("{}:{}: key '{}' appears twice in one mapping (first on line {}); YAML would keep "
                      "the first value silently",
                      file_, line, *scalar, seen->second));
    }
  }
  std::string file_;
  std::vector<Frame> frames_;
  int last_document_start_ = -1;
};

}  // namespace

YAML::Node load_yaml_file(const std::string& file) {
  if (!std::filesystem::exists(file)) throw Error(fmt::format("{}: no such file", file));
  try {
    {
      std::ifstream in(file);
      YAML::Parser parser(in);
      DuplicateKeyCheck check(file);
      while (parser.HandleNextDocument(check)) {
      }
    }
    return YAML::LoadFile(file);
  } catch (const YAML::ParserException& e) {
    throw Error(
        fmt::format("{}:{}:{}: YAML syntax error: {}", file, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
}

std::string case_kind(const YAML::Node& root, const std::string& file) {
  YAML::Node resolved;
  try {
    MapReader top(root, "", resolved);  // a top level that is no mapping fails here, named with the file
    return top.choice("kind", "", {"dem", "structure", "damper", "packing", "study"});
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", file, e.what()));
  }
}

void expect_kind(MapReader& top, const std::string& wanted, const std::string& what) {
  const std::string kind = top.choice("kind", "", {"dem", "structure", "damper"});
  if (kind != wanted) top.fail("kind", fmt::format("'{}' is not {}", kind, what));
  // What pdamp derived from the case, in config.resolved.yaml for the reader; computed anew, never read.
  top.allow("derived");
}

void write_yaml_file(const std::string& path, const YAML::Node& tree) {
  YAML::Emitter emitter;
  emitter.SetDoublePrecision(12);
  emitter << tree;
  write_text_file(path, std::string(emitter.c_str()) + "\n");
}

}  // namespace pdamp::io
