#pragma once
// Levelled logging to stderr. The threshold is process-wide (like a terminal's verbosity),
// set from code or from the ENGINE_LOG environment variable (trace|debug|info|warn|error|off).

#include <fmt/core.h>

#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace engine::core {

enum class LogLevel { trace = 0, debug, info, warn, error, off };

std::string_view log_level_name(LogLevel level);
std::optional<LogLevel> log_level_parse(std::string_view text);

void log_set_level(LogLevel level);
LogLevel log_level();

/// Replaces the stderr sink (tests capture output this way); an empty function restores stderr.
using LogSink = std::function<void(LogLevel, std::string_view)>;
void log_set_sink(LogSink sink);

void log_write(LogLevel level, std::string_view message);

template <typename... Args>
void log(LogLevel level, fmt::format_string<Args...> f, Args&&... args) {
  if (level < log_level()) return;
  log_write(level, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void log_debug(fmt::format_string<Args...> f, Args&&... args) { log(LogLevel::debug, f, std::forward<Args>(args)...); }
template <typename... Args>
void log_info(fmt::format_string<Args...> f, Args&&... args) { log(LogLevel::info, f, std::forward<Args>(args)...); }
template <typename... Args>
void log_warn(fmt::format_string<Args...> f, Args&&... args) { log(LogLevel::warn, f, std::forward<Args>(args)...); }
template <typename... Args>
void log_error(fmt::format_string<Args...> f, Args&&... args) { log(LogLevel::error, f, std::forward<Args>(args)...); }

}  // namespace engine::core
