#pragma once
// Value-type error used for every failure a user can cause (bad file, no device, ...).

#include <stdexcept>
#include <string>
#include <string_view>

namespace engine::core {

enum class ErrorCode {
  invalid_argument,  ///< a parameter or option is out of range
  not_found,         ///< a file, joint, device or entry does not exist
  parse_error,       ///< malformed input; the message names file and line or field
  io_error,          ///< reading or writing failed
  unsupported,       ///< well-formed but not handled (e.g. an unknown version)
  device_error,      ///< a sensor or GPU failed
  internal,          ///< a bug: an invariant did not hold
};

std::string_view error_code_name(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::internal;
  std::string message;

  /// "parse_error: walk.bvh:12: expected 6 channels" style text for logs and tools.
  std::string to_string() const;
};

/// Thrown only for unrecoverable conditions (driver lost, internal invariant broken).
class FatalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace engine::core
