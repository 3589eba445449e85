#pragma once
// A small ordered JSON object writer for summary.json (keys keep their insertion order).
#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace pdamp::io {

class JsonObject {
 public:
  JsonObject& set(const std::string& key, double value);
  JsonObject& set(const std::string& key, std::int64_t value);
  JsonObject& set(const std::string& key, int value) { return set(key, static_cast<std::int64_t>(value)); }
  JsonObject& set(const std::string& key, std::size_t value) {
    return set(key, static_cast<std::int64_t>(value));
  }
  JsonObject& set(const std::string& key, bool value);
  JsonObject& set(const std::string& key, const std::string& value);
  JsonObject& set(const std::string& key, const char* value) { return set(key, std::string(value)); }
  JsonObject& set(const std::string& key, const JsonObject& value);
  JsonObject& set(const std::string& key, const std::vector<double>& values);
  JsonObject& set(const std::string& key, const std::vector<std::string>& values);
  /// An array of objects; objects holding only scalars are written one per line.
  JsonObject& set(const std::string& key, const std::vector<JsonObject>& values);
  JsonObject& set_null(const std::string& key);

  std::string dump(int indent = 2) const;

 private:
  std::string render(int indent, int depth) const;
  bool flat() const;  ///< scalars only
  std::string render_inline() const;
  std::vector<std::pair<std::string, std::string>> entries_;  // key, rendered value (objects rendered lazily)
  std::vector<std::pair<std::string, JsonObject>> children_;
  std::vector<std::pair<std::string, std::vector<JsonObject>>> arrays_;
  std::vector<int> kinds_;  // 0 scalar (entries_), 1 object (children_), 2 array of objects (arrays_)
};

std::string json_quote(const std::string& text);
/// Writes the text to `path` atomically (a temporary file renamed over the target).
void write_text_file(const std::string& path, const std::string& text);
/// Writes `path` through `write` into a temporary file beside it and renames it into place, so that no reader
/// ever sees half a file (write_text_file is this with the text).
void write_file(const std::string& path, const std::function<void(std::ostream&)>& write);
/// The whole file as text; pdamp::Error naming the file if it cannot be read.
std::string read_text_file(const std::string& path);

}  // namespace pdamp::io
