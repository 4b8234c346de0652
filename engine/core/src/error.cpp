#include <engine/core/assert.hpp>
#include <engine/core/error.hpp>

#include <fmt/core.h>

namespace engine::core {

std::string_view error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::invalid_argument: return "invalid_argument";
    case ErrorCode::not_found: return "not_found";
    case ErrorCode::parse_error: return "parse_error";
    case ErrorCode::io_error: return "io_error";
    case ErrorCode::unsupported: return "unsupported";
    case ErrorCode::device_error: return "device_error";
    case ErrorCode::internal: return "internal";
  }
  return "unknown";
}

std::string Error::to_string() const { return fmt::format("{}: {}", error_code_name(code), message); }

void assert_fail(const char* condition, const std::string& message, const char* file, int line) {
  throw FatalError(fmt::format("{}:{}: assertion '{}' failed: {}", file, line, condition, message));
}

}  // namespace engine::core
