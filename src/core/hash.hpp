#pragma once
// FNV-1a, 64 bits: the fingerprint of cached packings, saved beds and checkpointed cases. Not cryptographic;
// it tells a changed input from an unchanged one.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <type_traits>
#include <vector>

namespace pdamp {

class Fnv1a {
 public:
  Fnv1a& add(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < size; ++k) hash_ = (hash_ ^ p[k]) * 1099511628211ull;
    return *this;
  }
  Fnv1a& add(std::string_view text) { return add(text.data(), text.size()); }
  template <typename T>
  Fnv1a& add(const std::vector<T>& values) {
    static_assert(std::is_trivially_copyable_v<T>);
    return add(values.data(), values.size() * sizeof(T));
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 1469598103934665603ull;
};

}  // namespace pdamp
