#include "io/study_config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>

#include "core/error.hpp"
#include "io/config_reader.hpp"
#include "io/record_path.hpp"

namespace pdamp::io {
namespace {

namespace fs = std::filesystem;

std::string path_text(const std::vector<KeyStep>& steps, std::size_t n) {
  std::string out;
  for (std::size_t k = 0; k < n; ++k) {
    if (steps[k].is_index()) {
      out += fmt::format("[{}]", steps[k].index);
    } else {
      out += (out.empty() ? "" : ".") + steps[k].key;
    }
  }
  return out;
}

std::vector<std::string> map_keys(const YAML::Node& node) {
  std::vector<std::string> keys;
  for (auto it = node.begin(); it != node.end(); ++it) keys.push_back(it->first.Scalar());
  std::sort(keys.begin(), keys.end());
  return keys;
}

/// The node at `steps` in `base`; throws (with `where` naming the study key) if any step is missing.
YAML::Node find_in_base(const YAML::Node& base, const std::vector<KeyStep>& steps, const std::string& where,
                        const std::string& base_file) {
  YAML::Node node = YAML::Clone(base);  // a private copy: walking a yaml-cpp tree must not touch the base
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const std::string parent = k == 0 ? std::string("the top level") : path_text(steps, k);
    YAML::Node next;
    if (steps[k].is_index()) {
      if (!node.IsSequence()) {
        throw Error(fmt::format("{}: {} of the base case {} is {}, not a list", where, parent, base_file,
                                node.IsMap() ? "a mapping" : fmt::format("'{}'", value_text(node))));
      }
      if (steps[k].index >= node.size()) {
        throw Error(fmt::format(
            "{}: {} of the base case {} has {} {}", where, parent, base_file, node.size(),
            node.size() == 1 ? "entry, index 0" : fmt::format("entries, indices 0 to {}", node.size() - 1)));
      }
      next = node[steps[k].index];
    } else {
      if (!node.IsMap()) {
        throw Error(fmt::format("{}: {} of the base case {} is {}, not a mapping", where, parent, base_file,
                                node.IsSequence() ? "a list" : fmt::format("'{}'", value_text(node))));
      }
      bool found = false;
      for (auto it = node.begin(); it != node.end(); ++it) {
        if (it->first.Scalar() == steps[k].key) {
          next = it->second;
          found = true;
          break;
        }
      }
      if (!found) {
        throw Error(fmt::format("{}: '{}' is not a key of the base case {}; keys under {}: {}", where,
                                path_text(steps, k + 1), base_file, parent, fmt::join(map_keys(node), ", ")));
      }
    }
    node.reset(next);  // reset(), not operator=: assignment would overwrite the parent's value
  }
  return node;
}

enum class ValueType { any, number, boolean, text, list, mapping };

ValueType type_of(const YAML::Node& node) {
  if (node.IsSequence()) return ValueType::list;
  if (node.IsMap()) return ValueType::mapping;
  if (!node.IsScalar()) return ValueType::any;
  std::string lower = node.Scalar();
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (lower == "true" || lower == "false") return ValueType::boolean;
  double number = 0.0;
  if (YAML::convert<double>::decode(node, number)) return ValueType::number;
  return ValueType::text;
}

std::string type_name(ValueType type) {
  switch (type) {
    case ValueType::number:
      return "a number";
    case ValueType::boolean:
      return "true or false";
    case ValueType::text:
      return "a text value";
    case ValueType::list:
      return "a list";
    case ValueType::mapping:
      return "a mapping";
    default:
      return "a value";
  }
}

/// Throws unless `value` can replace `base_value`: the same kind of YAML value, and a finite number for a
/// number. Everything else (ranges, list lengths, allowed words) the case's own validation checks.
void check_value_type(const YAML::Node& value, const YAML::Node& base_value, const std::string& where) {
  const ValueType expected = type_of(base_value);
  if (expected == ValueType::any) return;
  const ValueType given = type_of(value);
  const std::string shown = value.IsScalar() ? fmt::format("'{}'", value.Scalar()) : type_name(given);
  const bool text_ok = expected == ValueType::text && value.IsScalar();
  if (given != expected && !text_ok) {
    throw Error(fmt::format("{}: {}, expected {} like the base case's {}", where, shown, type_name(expected),
                            value_text(base_value)));
  }
  if (given == ValueType::number && !std::isfinite(value.as<double>())) {
    throw Error(fmt::format("{}: {}, expected a finite number", where, shown));
  }
}

/// Keys whose text value is a file name in every case kind so far.
bool is_file_key(const std::string& key) {
  return key == "file" || key == "gmsh" || (key.size() > 5 && key.compare(key.size() - 5, 5, "_file") == 0);
}

/// Resolves relative file names against `dir`, so that a case written elsewhere still finds its files: made
/// relative to `case_dir`, the folder the case is written to (docs/workflow.md, "Paths in records"), or
/// absolute when `case_dir` is empty. A value counts as a file name when its key says so (file, gmsh,
/// *_file), or when it looks like one (has a '.' or '/', is not a number) and names an existing file next to
/// the case; the latter covers keys of case kinds this code does not know. Names starting with {prepared} are
/// left as they are.
YAML::Node with_absolute_files(const YAML::Node& node, const std::string& key, const fs::path& dir,
                               const fs::path& case_dir) {
  if (node.IsScalar()) {
    const std::string& text = node.Scalar();
    const fs::path path(text);
    if (text.empty() || path.is_absolute() || type_of(node) != ValueType::text) return node;
    // A file of the study's prepared packings: absolute once the placeholder names the folder.
    if (text.rfind(kPreparedPlaceholder, 0) == 0) return node;
    const bool looks_like_file =
        text.find_first_of("./") != std::string::npos && fs::is_regular_file(dir / path);
    if (!is_file_key(key) && !looks_like_file) return node;
    const fs::path resolved = (dir / path).lexically_normal();
    return YAML::Node(case_dir.empty() ? resolved.string() : path_in_record(resolved, case_dir));
  }
  if (node.IsMap()) {
    YAML::Node out(YAML::NodeType::Map);
    for (auto it = node.begin(); it != node.end(); ++it)
      out[it->first.Scalar()] = with_absolute_files(it->second, it->first.Scalar(), dir, case_dir);
    out.SetStyle(node.Style());
    return out;
  }
  if (node.IsSequence()) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (std::size_t k = 0; k < node.size(); ++k)
      out.push_back(with_absolute_files(node[k], key, dir, case_dir));
    out.SetStyle(node.Style());
    return out;
  }
  return node;
}

/// Replaces the value at `steps` (which exists, find_in_base checked) by `value`.
void set_at(YAML::Node node, const std::vector<KeyStep>& steps, std::size_t k, const YAML::Node& value) {
  const KeyStep& step = steps[k];
  if (k + 1 == steps.size()) {
    if (step.is_index()) {
      node[step.index] = value;
    } else {
      node[step.key] = value;
    }
    return;
  }
  // Passing node[...] by value gives a new handle on the child; no assignment touches the tree.
  if (step.is_index()) {
    set_at(node[step.index], steps, k + 1, value);
  } else {
    set_at(node[step.key], steps, k + 1, value);
  }
}

/// Letters, digits and . _ + - stay; every other run of characters becomes one '_'.
std::string folder_name(const std::string& text) {
  std::string out;
  for (char c : text) {
    const bool keep =
        std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '+' || c == '-';
    if (keep) {
      out += c;
    } else if (!out.empty() && out.back() != '_') {
      out += '_';
    }
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  if (out.empty() || out[0] == '.') out = "v" + out;
  return out;
}

/// Text list under `key` (a list of words), or `fallback` when absent.
std::vector<std::string> text_list(MapReader& reader, const std::string& key,
                                   const std::vector<std::string>& fallback, YAML::Node resolved) {
  reader.allow(key);
  std::vector<std::string> out = fallback;
  if (reader.has(key)) {
    const YAML::Node list = reader.node()[key];
    if (!list.IsSequence()) reader.fail(key, fmt::format("'{}', expected a list of keys", value_text(list)));
    if (list.size() == 0) reader.fail(key, "an empty list, expected at least one key");
    out.clear();
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::string item_key = fmt::format("{}[{}]", key, k);
      if (!list[k].IsScalar() || list[k].Scalar().empty())
        reader.fail(item_key, fmt::format("{}, expected a key name", value_text(list[k])));
      const std::string& name = list[k].Scalar();
      const bool valid = std::all_of(name.begin(), name.end(), [](unsigned char c) {
        return std::isalnum(c) || c == '_' || c == '.' || c == '-';
      });
      if (!valid)
        reader.fail(item_key, fmt::format("'{}', expected a key name (letters, digits, _ . -)", name));
      if (std::find(out.begin(), out.end(), name) != out.end())
        reader.fail(item_key, fmt::format("'{}' is listed twice", name));
      out.push_back(name);
    }
  }
  resolved[key] = out;
  return out;
}

struct VariedKey {
  std::string path;
  std::vector<KeyStep> steps;
  std::vector<YAML::Node> values;  // with file names made absolute against the study's folder
  std::vector<std::string> texts;  // the values as written in the study
};

std::vector<VariedKey> read_vary(MapReader& top, const YAML::Node& base, const std::string& base_file,
                                 const fs::path& study_dir, const fs::path& case_dir, YAML::Node resolved) {
  top.allow("vary");
  if (!top.has("vary")) top.fail("vary", "missing, expected a mapping of key paths to lists of values");
  const YAML::Node vary = top.node()["vary"];
  if (!vary.IsMap() || vary.size() == 0)
    top.fail("vary", "expected a mapping of key paths to lists of values, e.g. powder.friction: [0.2, 0.4]");
  std::vector<VariedKey> keys;
  for (auto it = vary.begin(); it != vary.end(); ++it) {
    VariedKey varied;
    varied.path = it->first.Scalar();
    const std::string where = "vary." + varied.path;
    try {
      varied.steps = parse_key_path(varied.path);
    } catch (const Error& e) {
      throw Error(fmt::format("{}: {}", where, e.what()));
    }
    for (const VariedKey& other : keys) {
      const std::string& a = other.path;
      const std::string& b = varied.path;
      const auto nested = [](const std::string& outer, const std::string& inner) {
        return inner.size() > outer.size() && inner.compare(0, outer.size(), outer) == 0 &&
               (inner[outer.size()] == '.' || inner[outer.size()] == '[');
      };
      if (a == b) throw Error(fmt::format("{}: given twice", where));
      if (nested(a, b) || nested(b, a))
        throw Error(fmt::format("{}: overlaps vary.{}; vary a key or its parent, not both", where, a));
    }
    const YAML::Node base_value = find_in_base(base, varied.steps, where, base_file);
    const YAML::Node list = it->second;
    if (!list.IsSequence()) {
      throw Error(fmt::format("{}: {}, expected a list of values, e.g. [{}]", where,
                              list.IsScalar() ? fmt::format("'{}'", list.Scalar()) : "a mapping",
                              value_text(base_value)));
    }
    if (list.size() == 0) throw Error(fmt::format("{}: an empty list, expected at least one value", where));
    const std::string last_key = varied.steps.back().is_index() ? "" : varied.steps.back().key;
    for (std::size_t k = 0; k < list.size(); ++k) {
      check_value_type(list[k], base_value, fmt::format("{}[{}]", where, k));
      varied.values.push_back(with_absolute_files(YAML::Clone(list[k]), last_key, study_dir, case_dir));
      varied.texts.push_back(value_text(list[k]));
    }
    resolved[varied.path] = YAML::Clone(list);
    keys.push_back(std::move(varied));
  }
  return keys;
}

/// The label of one variant from a template with {key.path}, {seed} and {index} placeholders.
std::string expand_label(const std::string& pattern, const std::vector<VariedKey>& keys,
                         const std::vector<std::size_t>& choice, const std::optional<std::int64_t>& seed,
                         std::size_t index, std::size_t n_variants) {
  std::string out;
  std::size_t pos = 0;
  while (pos < pattern.size()) {
    const std::size_t open = pattern.find('{', pos);
    if (open == std::string::npos) {
      out += pattern.substr(pos);
      break;
    }
    out += pattern.substr(pos, open - pos);
    const std::size_t close = pattern.find('}', open);
    if (close == std::string::npos) throw Error(fmt::format("label: '{}', a '{{' without '}}'", pattern));
    std::string name = pattern.substr(open + 1, close - open - 1);
    // {key|stem}: the stem of a file name value (packing_phi0.500 of .../packing_phi0.500.csv).
    const bool stem = name.size() > 5 && name.substr(name.size() - 5) == "|stem";
    if (stem) name.resize(name.size() - 5);
    if (name == "index") {
      out += fmt::format("{:0{}}", index + 1, fmt::format("{}", n_variants).size());
    } else if (name == "seed") {
      if (!seed) throw Error(fmt::format("label: '{}' uses {{seed}}, but the study has no seeds", pattern));
      out += fmt::format("{}", *seed);
    } else {
      const auto key =
          std::find_if(keys.begin(), keys.end(), [&](const VariedKey& k) { return k.path == name; });
      if (key == keys.end()) {
        std::vector<std::string> names{"index", "seed"};
        for (const VariedKey& k : keys) names.push_back(k.path);
        throw Error(fmt::format("label: '{{{}}}' is not a varied key; allowed in braces: {}", name,
                                fmt::join(names, ", ")));
      }
      const std::string& text = key->texts[choice[static_cast<std::size_t>(key - keys.begin())]];
      out += stem ? fs::path(text).stem().string() : text;
    }
    pos = close + 1;
  }
  return folder_name(out);
}

/// name_value per varied key, joined by '-', with -seedN: e.g. friction_0.2-restitution_0.4-seed3.
std::string default_label(const std::vector<VariedKey>& keys, const std::vector<std::size_t>& choice,
                          const std::optional<std::int64_t>& seed) {
  std::vector<std::string> parts;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    // The last key with the indices after it: loads[0].pressure -> pressure, walls[0].point[2] -> point_2.
    const std::vector<KeyStep>& steps = keys[k].steps;
    std::size_t last_key = steps.size() - 1;
    while (steps[last_key].is_index()) --last_key;
    std::string name = steps[last_key].key;
    for (std::size_t s = last_key + 1; s < steps.size(); ++s) name += fmt::format("_{}", steps[s].index);
    parts.push_back(folder_name(name) + "_" + folder_name(keys[k].texts[choice[k]]));
  }
  if (seed) parts.push_back(fmt::format("seed{}", *seed));
  return fmt::format("{}", fmt::join(parts, "-"));
}

std::string emit(const YAML::Node& tree) {
  YAML::Emitter emitter;
  emitter.SetDoublePrecision(12);
  emitter << tree;
  return std::string(emitter.c_str()) + "\n";
}

}  // namespace

std::vector<KeyStep> parse_key_path(const std::string& path) {
  std::vector<KeyStep> steps;
  if (path.empty()) throw Error("an empty key path");
  std::size_t pos = 0;
  while (pos <= path.size()) {
    const std::size_t dot = std::min(path.find('.', pos), path.size());
    const std::string part = path.substr(pos, dot - pos);
    const std::size_t bracket = part.find('[');
    const std::string key = part.substr(0, bracket);
    if (key.empty()) throw Error(fmt::format("'{}', a key path needs a name before each '.' and '['", path));
    steps.push_back({key, 0});
    std::size_t at = bracket;
    while (at != std::string::npos) {
      const std::size_t close = part.find(']', at);
      const std::string digits = close == std::string::npos ? "" : part.substr(at + 1, close - at - 1);
      if (digits.empty() ||
          !std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
        throw Error(fmt::format("'{}', expected an index like [0] after '{}'", path, key));
      steps.push_back({"", static_cast<std::size_t>(std::stoull(digits))});
      at = close + 1 < part.size() ? close + 1 : std::string::npos;
      if (at != std::string::npos && part[at] != '[')
        throw Error(fmt::format("'{}', unexpected '{}' after an index", path, part.substr(at)));
    }
    pos = dot + 1;
  }
  return steps;
}

const std::vector<std::string>& default_collect_keys() {
  static const std::vector<std::string> keys{
      "zeta_1",        "zeta_2", "zeta_bar_5",  "frequency_hz",
      "tip_release_m", "phi",    "n_particles", "coupling_iterations_mean",
      "wall_s",        "status"};
  return keys;
}

std::string value_text(const YAML::Node& value) {
  if (!value || value.IsNull()) return "";
  if (value.IsScalar()) return value.Scalar();
  YAML::Emitter emitter;
  emitter << YAML::Flow << value;
  return emitter.c_str();
}

StudyConfig read_study(const YAML::Node& study, const std::string& study_file, const YAML::Node& base,
                       const std::string& base_file, const std::string& variants_dir) {
  // Every variant's folder lies directly in variants_dir: a path relative to one of them is relative to all.
  const fs::path case_dir = variants_dir.empty() ? fs::path() : fs::path(variants_dir) / "variant";
  StudyConfig config;
  config.file = study_file;
  config.base_file = fs::absolute(base_file).lexically_normal().string();
  config.base_kind = case_kind(base, base_file);
  const fs::path study_dir = fs::absolute(study_file).parent_path();
  const fs::path base_dir = fs::path(config.base_file).parent_path();
  YAML::Node& resolved = config.resolved;
  try {
    MapReader top(study, "", resolved);
    // Unknown keys first: a misspelt `collect` must not surface as an error about the plot's keys.
    const std::vector<std::string> allowed{"base", "collect", "combine",  "kind",  "label",
                                           "plot", "prepare", "seed_key", "seeds", "vary"};
    for (auto it = study.begin(); it != study.end(); ++it) {
      if (std::find(allowed.begin(), allowed.end(), it->first.Scalar()) == allowed.end())
        top.fail(it->first.Scalar(), fmt::format("unknown key; allowed here: {}", fmt::join(allowed, ", ")));
    }
    top.choice("kind", "", {"study"});
    top.allow("base");
    resolved["base"] = config.base_file;
    if (top.has("prepare")) {
      fs::path prepare = top.text("prepare");
      if (prepare.is_relative()) prepare = study_dir / prepare;
      prepare = prepare.lexically_normal();
      if (!fs::is_regular_file(prepare))
        top.fail("prepare", fmt::format("'{}': no such file", prepare.string()));
      const YAML::Node packing = load_yaml_file(prepare.string());
      if (case_kind(packing, prepare.string()) != "packing")
        top.fail("prepare", fmt::format("'{}' is not a kind: packing case", prepare.string()));
      if (!packing["packing_density"] || !packing["packing_density"].IsSequence())
        top.fail("prepare",
                 fmt::format("'{}': packing_density must be a list of targets (the study's packings "
                             "go into one folder)",
                             prepare.string()));
      config.prepare_file = prepare.string();
      resolved["prepare"] = config.prepare_file;
    }
    const std::vector<VariedKey> keys =
        read_vary(top, base, base_file, study_dir, case_dir, resolved["vary"]);
    for (const VariedKey& key : keys) config.varied_keys.push_back(key.path);
    config.combine = top.choice("combine", "product", {"product", "zip"});

    std::vector<std::int64_t> seeds;
    if (top.has("seeds")) {
      seeds = top.integers("seeds");
      if (seeds.empty()) top.fail("seeds", "an empty list, expected at least one seed or no seeds key");
      config.seed_key = top.text("seed_key");
      const std::vector<KeyStep> steps = parse_key_path(config.seed_key);
      const YAML::Node base_seed = find_in_base(base, steps, "seed_key", base_file);
      if (type_of(base_seed) != ValueType::number)
        top.fail("seed_key", fmt::format("'{}' is '{}' in the base case, not a number", config.seed_key,
                                         value_text(base_seed)));
      for (const VariedKey& key : keys) {
        if (key.path == config.seed_key) top.fail("seed_key", fmt::format("'{}' is also varied", key.path));
      }
    } else if (top.has("seed_key")) {
      top.fail("seed_key", "given without seeds");
    } else {
      top.allow("seeds");
      top.allow("seed_key");
    }

    std::vector<std::vector<std::size_t>> choices;  // per combination, the value index of each varied key
    if (config.combine == "zip") {
      for (const VariedKey& key : keys) {
        if (key.values.size() != keys[0].values.size()) {
          top.fail("combine",
                   fmt::format("zip needs lists of equal length; vary.{} has {} values, vary.{} has {}",
                               keys[0].path, keys[0].values.size(), key.path, key.values.size()));
        }
      }
      for (std::size_t v = 0; v < keys[0].values.size(); ++v) choices.emplace_back(keys.size(), v);
    } else {
      std::vector<std::size_t> odometer(keys.size(), 0);  // the last key turns fastest
      while (true) {
        choices.push_back(odometer);
        std::size_t k = keys.size();
        while (k > 0 && ++odometer[k - 1] == keys[k - 1].values.size()) odometer[--k] = 0;
        if (k == 0) break;
      }
    }

    const std::string label_pattern = top.text("label", "");
    const YAML::Node base_with_files = with_absolute_files(base, "", base_dir, case_dir);
    const std::size_t n_variants = choices.size() * std::max<std::size_t>(1, seeds.size());
    std::map<std::string, std::size_t> label_owner;
    for (const std::vector<std::size_t>& choice : choices) {
      std::vector<std::optional<std::int64_t>> seed_list(seeds.begin(), seeds.end());
      if (seed_list.empty()) seed_list.push_back(std::nullopt);
      for (const std::optional<std::int64_t>& seed : seed_list) {
        StudyVariant variant;
        variant.seed = seed;
        YAML::Node tree = YAML::Clone(base_with_files);
        std::vector<std::string> assigned;
        for (std::size_t k = 0; k < keys.size(); ++k) {
          set_at(tree, keys[k].steps, 0, YAML::Clone(keys[k].values[choice[k]]));
          variant.values.push_back(keys[k].texts[choice[k]]);
          assigned.push_back(fmt::format("{} = {}", keys[k].path, keys[k].texts[choice[k]]));
        }
        if (seed) {
          set_at(tree, parse_key_path(config.seed_key), 0, YAML::Node(*seed));
          assigned.push_back(fmt::format("{} = {}", config.seed_key, *seed));
        }
        const std::size_t index = config.variants.size();
        variant.label = label_pattern.empty()
                            ? default_label(keys, choice, seed)
                            : expand_label(label_pattern, keys, choice, seed, index, n_variants);
        const auto [owner, inserted] = label_owner.emplace(variant.label, index);
        if (!inserted) {
          top.fail("label",
                   fmt::format("variants {} and {} both get the label '{}'; use a label with more keys "
                               "or {{index}}",
                               owner->second + 1, index + 1, variant.label));
        }
        auto named = [&case_dir](const fs::path& file) {
          return case_dir.empty() ? fs::absolute(file).lexically_normal().string()
                                  : path_in_record(file, case_dir);
        };
        variant.case_text =
            fmt::format("# Variant {} of the study {}: {}\n# base case: {}\n", variant.label,
                        named(study_file), fmt::join(assigned, ", "), named(config.base_file)) +
            emit(tree);
        config.variants.push_back(std::move(variant));
      }
    }

    config.collect = text_list(top, "collect", default_collect_keys(), resolved);
    for (std::size_t k = 0; k < config.collect.size(); ++k) {
      const std::string& name = config.collect[k];
      if (name.rfind(kMonitorPeakPrefix, 0) == 0) {
        const std::string component = name.substr(std::string(kMonitorPeakPrefix).size());
        if (component != "ux" && component != "uy" && component != "uz")
          top.fail(fmt::format("collect[{}]", k),
                   fmt::format("'{}', a monitor statistic is {}ux, {}uy or {}uz", name, kMonitorPeakPrefix,
                               kMonitorPeakPrefix, kMonitorPeakPrefix));
      }
    }

    MapReader plot = top.map("plot", false);
    // x: a varied key, or a collected one (the packing density a packing file gives, say); a list draws one
    // trend plot per entry.
    std::vector<std::string> xs;
    if (plot.has("x") && plot.node()["x"].IsSequence()) {
      xs = text_list(plot, "x", {}, resolved["plot"]);
      if (xs.empty()) plot.fail("x", "an empty list, expected at least one key");
    } else {
      xs = {plot.text("x", keys[0].path)};
    }
    for (std::size_t k = 0; k < xs.size(); ++k) {
      const bool varied =
          std::find(config.varied_keys.begin(), config.varied_keys.end(), xs[k]) != config.varied_keys.end();
      const bool collected =
          std::find(config.collect.begin(), config.collect.end(), xs[k]) != config.collect.end();
      if (!varied && !collected)
        plot.fail(xs.size() > 1 ? fmt::format("x[{}]", k) : "x",
                  fmt::format("'{}' is neither a varied nor a collected key; varied: {}; collected: {}",
                              xs[k], fmt::join(config.varied_keys, ", "), fmt::join(config.collect, ", ")));
    }
    config.plot.x = xs.front();
    config.plot.more_x.assign(xs.begin() + 1, xs.end());
    std::vector<std::string> zetas;
    for (const std::string& name : config.collect) {
      if (name.rfind("zeta", 0) == 0) zetas.push_back(name);
    }
    config.plot.y = text_list(plot, "y", zetas, resolved["plot"]);
    for (std::size_t k = 0; k < config.plot.y.size(); ++k) {
      if (std::find(config.collect.begin(), config.collect.end(), config.plot.y[k]) == config.collect.end())
        plot.fail(fmt::format("y[{}]", k), fmt::format("'{}' is not collected; collected: {}",
                                                       config.plot.y[k], fmt::join(config.collect, ", ")));
    }
    config.plot.component = plot.choice("component", "ux", {"ux", "uy", "uz"});
    plot.finish();
    top.finish();
    resolved["n_variants"] = config.variants.size();
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", study_file, e.what()));
  }
  return config;
}

StudyConfig read_study_file(const std::string& study_file, const std::string& variants_dir) {
  const YAML::Node study = load_yaml_file(study_file);
  if (!study.IsMap()) throw Error(fmt::format("{}: expected a mapping with kind: study", study_file));
  YAML::Node scratch;
  MapReader top(study, "", scratch);
  std::string base_name;
  try {
    top.choice("kind", "", {"study"});
    base_name = top.text("base");
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", study_file, e.what()));
  }
  fs::path base_file(base_name);
  if (base_file.is_relative()) base_file = fs::absolute(study_file).parent_path() / base_file;
  base_file = base_file.lexically_normal();
  if (!fs::is_regular_file(base_file))
    throw Error(fmt::format("{}: base: '{}', no such file ({})", study_file, base_name, base_file.string()));
  return read_study(study, study_file, load_yaml_file(base_file.string()), base_file.string(), variants_dir);
}

namespace {

bool same_tree(const YAML::Node& a, const YAML::Node& b) {
  if (a.Type() != b.Type()) return false;
  switch (a.Type()) {
    case YAML::NodeType::Scalar: {
      if (a.Scalar() == b.Scalar()) return true;
      double x = 0.0, y = 0.0;
      return YAML::convert<double>::decode(a, x) && YAML::convert<double>::decode(b, y) && x == y;
    }
    case YAML::NodeType::Sequence: {
      if (a.size() != b.size()) return false;
      for (std::size_t k = 0; k < a.size(); ++k)
        if (!same_tree(a[k], b[k])) return false;
      return true;
    }
    case YAML::NodeType::Map: {
      if (a.size() != b.size()) return false;
      for (const auto& entry : a) {
        const YAML::Node key = entry.first;
        if (!key.IsScalar()) return false;  // cases have text keys only
        const YAML::Node other = b[key.Scalar()];
        if (!other.IsDefined() || !same_tree(entry.second, other)) return false;
      }
      return true;
    }
    default:  // null, undefined
      return true;
  }
}

}  // namespace

bool same_case_text(const std::string& a, const std::string& b) {
  if (a == b) return true;
  try {
    return same_tree(YAML::Load(a), YAML::Load(b));
  } catch (const YAML::Exception&) {
    return false;
  }
}

}  // namespace pdamp::io
