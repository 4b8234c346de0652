#pragma once
// What every fuzz target shares: the rules an importer's failure must keep (docs/RELIABILITY.md),
// checked on every error so that a break is a crash the fuzzer reports, and the project files a
// target needs besides its input.

#include <engine/core/error.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <utility>

namespace engine::fuzz {

/// Logs discarded (after check_text), so a run prints only libFuzzer's own lines. Call once from
/// LLVMFuzzerInitialize.
void quiet_logs();

/// Aborts unless `text` is one line of printable UTF-8 of at most 1000 bytes.
void check_text(std::string_view text, std::string_view what);
/// Aborts unless the error keeps the rules: check_text, and it starts with "FILE:" for one of the
/// names the input was given under.
void check_error(const core::Error& error, std::string_view file_name, std::string_view other_file_name = {});
/// Aborts unless a name an importer kept is printable UTF-8 (any length).
void check_name(std::string_view name);

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Two inputs in one: the bytes before the first NUL and those after it (nullopt without a NUL).
std::pair<std::string_view, std::optional<std::string_view>> split_at_nul(std::string_view bytes);

}  // namespace engine::fuzz
