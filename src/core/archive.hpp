#pragma once
// Binary archives of a run's state, for checkpoints (docs/reliability.md, "Restart"). Every field is written
// with its name, so that a reader meeting another layout says which field it expected and which it found,
// rather than reading garbage. Values are raw bytes in the machine's own representation: a checkpoint is
// read back on the machine type that wrote it (x86-64, little endian), like a LAMMPS binary restart file.
//
// A class makes its state archivable with one member template that lists its fields in order,
//   template <class Archive> void archive_state(Archive& a) { a("time", time_); a("positions", x_); }
// which both ArchiveWriter and ArchiveReader accept; the writer reads the fields, the reader assigns them.
#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <istream>
#include <ostream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/error.hpp"
#include "core/hash.hpp"

namespace pdamp {

template <typename T>
inline constexpr bool kArchivable = std::is_trivially_copyable_v<T> && !std::is_pointer_v<T>;

class ArchiveWriter {
 public:
  static constexpr bool kReading = false;
  explicit ArchiveWriter(std::ostream& out) : out_(out) {}

  template <typename T>
  void operator()(std::string_view name, const T& value) {
    static_assert(kArchivable<T>, "only trivially copyable values are archived");
    write_name(name);
    write_size(sizeof(T));
    bytes(&value, sizeof(T));
  }
  template <typename T>
  void operator()(std::string_view name, const std::vector<T>& values) {
    if constexpr (kArchivable<T>) {
      write_name(name);
      write_size(sizeof(T));
      write_size(values.size());
      bytes(values.data(), values.size() * sizeof(T));
    } else {
      // A vector of vectors (or of other archivable containers): its size, then each element.
      write_name(name);
      write_size(0);
      write_size(values.size());
      for (const T& v : values) (*this)(name, v);
    }
  }
  void operator()(std::string_view name, const std::string& text) {
    write_name(name);
    write_size(1);
    write_size(text.size());
    bytes(text.data(), text.size());
  }
  void operator()(std::string_view name, const std::vector<bool>&) = delete;

  /// The bytes written so far.
  std::uint64_t size() const { return size_; }
  /// The FNV-1a hash of those bytes (a checkpoint's checksum).
  std::uint64_t checksum() const { return hash_.value(); }

 private:
  void bytes(const void* p, std::size_t n) {
    out_.write(static_cast<const char*>(p), static_cast<std::streamsize>(n));
    hash_.add(p, n);
    size_ += n;
  }
  void write_size(std::uint64_t n) { bytes(&n, sizeof n); }
  void write_name(std::string_view name) {
    write_size(name.size());
    bytes(name.data(), name.size());
  }

  std::ostream& out_;
  std::uint64_t size_ = 0;
  Fnv1a hash_;
};

class ArchiveReader {
 public:
  static constexpr bool kReading = true;
  /// `source` names the archive in error messages (a file name).
  ArchiveReader(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {}

  template <typename T>
  void operator()(std::string_view name, T& value) {
    static_assert(kArchivable<T>, "only trivially copyable values are archived");
    expect_name(name);
    expect_element_size(name, sizeof(T));
    bytes(&value, sizeof(T), name);
  }
  template <typename T>
  void operator()(std::string_view name, std::vector<T>& values) {
    expect_name(name);
    if constexpr (kArchivable<T>) {
      expect_element_size(name, sizeof(T));
      const std::uint64_t n = read_count(name, sizeof(T));
      values.resize(n);
      bytes(values.data(), n * sizeof(T), name);
    } else {
      expect_element_size(name, 0);
      const std::uint64_t n = read_count(name, 1);
      values.resize(n);
      for (T& v : values) (*this)(name, v);
    }
  }
  void operator()(std::string_view name, std::string& text) {
    expect_name(name);
    expect_element_size(name, 1);
    const std::uint64_t n = read_count(name, 1);
    text.resize(n);
    bytes(text.data(), n, name);
  }
  void operator()(std::string_view name, std::vector<bool>&) = delete;

  /// Fails with the archive's name and `message` (a reader's own consistency check).
  template <typename... Args>
  [[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) const {
    throw Error(fmt::format("{}: {}", source_, fmt::format(format, std::forward<Args>(args)...)));
  }
  const std::string& source() const { return source_; }

 private:
  void bytes(void* p, std::uint64_t n, std::string_view field) {
    in_.read(static_cast<char*>(p), static_cast<std::streamsize>(n));
    if (static_cast<std::uint64_t>(in_.gcount()) != n)
      fail("ends inside field '{}' (truncated, or not written by this version)", field);
  }
  std::uint64_t read_size(std::string_view field) {
    std::uint64_t n = 0;
    bytes(&n, sizeof n, field);
    return n;
  }
  void expect_name(std::string_view name) {
    const std::uint64_t n = read_size(name);
    if (n > 256)
      fail("expected field '{}', found a name of {} bytes (not a checkpoint of this layout)", name, n);
    std::string found(n, '\0');
    bytes(found.data(), n, name);
    if (found != name) fail("expected field '{}', found '{}' (written by another layout)", name, found);
  }
  void expect_element_size(std::string_view name, std::uint64_t size) {
    const std::uint64_t found = read_size(name);
    if (found != size) fail("field '{}' has elements of {} bytes, expected {}", name, found, size);
  }
  /// A vector's length, refused when the rest of the archive cannot hold it (a corrupt count).
  std::uint64_t read_count(std::string_view name, std::uint64_t element_size) {
    const std::uint64_t n = read_size(name);
    const std::streampos here = in_.tellg();
    in_.seekg(0, std::ios::end);
    const std::streampos end = in_.tellg();
    in_.seekg(here);
    const std::uint64_t left = static_cast<std::uint64_t>(end - here);
    if (element_size > 0 && n > left / element_size)
      fail(
          "field '{}' claims {} elements, more than the {} bytes left (truncated, or not written by this "
          "version)",
          name, n, left);
    return n;
  }

  std::istream& in_;
  std::string source_;
};

}  // namespace pdamp
