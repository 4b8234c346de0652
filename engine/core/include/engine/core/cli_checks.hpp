#pragma once
// Checks for numeric command-line options (CLI11 validators). CLI11's own Range lets NaN through
// (every comparison with NaN is false) and says nothing of infinities: these refuse anything that
// is not a finite number inside the range, and CLI11 puts the option's own name in the message.

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>

namespace engine::core {

/// A finite number in [lo, hi].
inline CLI::Validator finite_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const char* s = text.c_str();
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(s, &end);
        if (end == s || *end != '\0' || errno == ERANGE || !std::isfinite(v))
          return fmt::format("'{}' is not a finite number", text.substr(0, 40));
        if (v < lo || v > hi) return fmt::format("{} is outside [{}, {}]", text.substr(0, 40), lo, hi);
        return {};
      },
      fmt::format("in [{}, {}]", lo, hi));
}

/// A whole number in [lo, hi].
inline CLI::Validator whole_in(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const char* s = text.c_str();
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(s, &end, 10);
        if (end == s || *end != '\0' || errno == ERANGE) return fmt::format("'{}' is not a whole number", text.substr(0, 40));
        if (v < lo || v > hi) return fmt::format("{} is outside [{}, {}]", v, lo, hi);
        return {};
      },
      fmt::format("in [{}, {}]", lo, hi));
}

}  // namespace engine::core
