#include "io/json.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"

namespace pdamp::io {

std::string json_quote(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04x}", static_cast<int>(c));
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

namespace {
std::string number(double v) {
  return std::isfinite(v) ? fmt::format("{:.10g}", v) : "null";
}
}  // namespace

JsonObject& JsonObject::set(const std::string& key, double value) {
  entries_.emplace_back(key, number(value));
  kinds_.push_back(0);
  return *this;
}
JsonObject& JsonObject::set(const std::string& key, std::int64_t value) {
  entries_.emplace_back(key, fmt::format("{}", value));
  kinds_.push_back(0);
  return *this;
}
JsonObject& JsonObject::set(const std::string& key, bool value) {
  entries_.emplace_back(key, value ? "true" : "false");
  kinds_.push_back(0);
  return *this;
}
JsonObject& JsonObject::set(const std::string& key, const std::string& value) {
  entries_.emplace_back(key, json_quote(value));
  kinds_.push_back(0);
  return *this;
}
JsonObject& JsonObject::set(const std::string& key, const std::vector<double>& values) {
  std::string list = "[";
  for (std::size_t k = 0; k < values.size(); ++k) list += (k ? ", " : "") + number(values[k]);
  entries_.emplace_back(key, list + "]");
  kinds_.push_back(0);
  return *this;
}
JsonObject& JsonObject::set(const std::string& key, const std::vector<std::string>& values) {
  std::string list = "[";
  for (std::size_t k = 0; k < values.size(); ++k) list += (k ? ", " : "") + json_quote(values[k]);
  entries_.emplace_back(key, list + "]");
  kinds_.push_back(0);
  return *this;
}
JsonObject& JsonObject::set(const std::string& key, const std::vector<JsonObject>& values) {
  arrays_.emplace_back(key, values);
  kinds_.push_back(2);
  return *this;
}
JsonObject& JsonObject::set_null(const std::string& key) {
  entries_.emplace_back(key, "null");
  kinds_.push_back(0);
  return *this;
}
JsonObject& JsonObject::set(const std::string& key, const JsonObject& value) {
  children_.emplace_back(key, value);
  kinds_.push_back(1);
  return *this;
}

std::string JsonObject::render(int indent, int depth) const {
  const std::string pad(static_cast<std::size_t>(indent * (depth + 1)), ' ');
  const std::string close_pad(static_cast<std::size_t>(indent * depth), ' ');
  std::string out = "{\n";
  std::size_t scalar = 0, child = 0, array = 0;
  for (std::size_t k = 0; k < kinds_.size(); ++k) {
    if (kinds_[k] == 0) {
      out += pad + json_quote(entries_[scalar].first) + ": " + entries_[scalar].second;
      ++scalar;
    } else if (kinds_[k] == 2) {
      const auto& [key, items] = arrays_[array++];
      out += pad + json_quote(key) + ": [";
      for (std::size_t i = 0; i < items.size(); ++i) {
        out += (i ? ",\n" : "\n") + pad + std::string(static_cast<std::size_t>(indent), ' ');
        out += items[i].flat() ? items[i].render_inline() : items[i].render(indent, depth + 2);
      }
      out += items.empty() ? "]" : "\n" + pad + "]";
    } else {
      out +=
          pad + json_quote(children_[child].first) + ": " + children_[child].second.render(indent, depth + 1);
      ++child;
    }
    out += k + 1 < kinds_.size() ? ",\n" : "\n";
  }
  return out + close_pad + "}";
}

bool JsonObject::flat() const {
  return children_.empty() && arrays_.empty();
}

std::string JsonObject::render_inline() const {
  std::string out = "{";
  for (std::size_t k = 0; k < entries_.size(); ++k)
    out += (k ? ", " : "") + json_quote(entries_[k].first) + ": " + entries_[k].second;
  return out + "}";
}

std::string JsonObject::dump(int indent) const {
  return render(indent, 0) + "\n";
}

void write_file(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary);
    if (!out) throw Error(fmt::format("{}: cannot write", path));
    write(out);
    if (!out) throw Error(fmt::format("{}: write failed", path));
  }
  std::filesystem::rename(temporary, path);
}

void write_text_file(const std::string& path, const std::string& text) {
  write_file(path, [&text](std::ostream& out) { out << text; });
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot read", path));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(fmt::format("{}: read failed", path));
  return text;
}

}  // namespace pdamp::io
