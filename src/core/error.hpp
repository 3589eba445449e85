#pragma once
// Errors of pdamp. Input and physical-sanity checks are always on (PDAMP_REQUIRE); they throw
// pdamp::Error with a message meant for the user. Internal invariants use assert().
#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace pdamp {

/// An error the user can act on: bad input, an impossible request, a diverging run.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

template <typename... Args>
[[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) {
  throw Error(fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace pdamp

/// Always-on check: throws pdamp::Error with the formatted message when the condition is false.
#define PDAMP_REQUIRE(condition, ...) \
  do {                                \
    if (!(condition)) {               \
      ::pdamp::fail(__VA_ARGS__);     \
    }                                 \
  } while (false)
