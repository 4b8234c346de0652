#include <engine/core/log.hpp>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <mutex>

namespace engine::core {
namespace {

LogLevel initial_level() {
  if (const char* env = std::getenv("ENGINE_LOG")) {
    if (auto level = log_level_parse(env)) return *level;
  }
  return LogLevel::info;
}

std::atomic<LogLevel>& level_ref() {
  static std::atomic<LogLevel> level{initial_level()};
  return level;
}

struct SinkState {
  std::mutex mutex;
  LogSink sink;
};
SinkState& sink_state() {
  static SinkState state;
  return state;
}

}  // namespace

std::string_view log_level_name(LogLevel level) {
  switch (level) {
    case LogLevel::trace: return "trace";
    case LogLevel::debug: return "debug";
    case LogLevel::info: return "info";
    case LogLevel::warn: return "warn";
    case LogLevel::error: return "error";
    case LogLevel::off: return "off";
  }
  return "?";
}

std::optional<LogLevel> log_level_parse(std::string_view text) {
  for (int i = 0; i <= static_cast<int>(LogLevel::off); ++i) {
    auto level = static_cast<LogLevel>(i);
    if (text == log_level_name(level)) return level;
  }
  return std::nullopt;
}

void log_set_level(LogLevel level) { level_ref().store(level); }
LogLevel log_level() { return level_ref().load(std::memory_order_relaxed); }

void log_set_sink(LogSink sink) {
  auto& state = sink_state();
  std::lock_guard lock(state.mutex);
  state.sink = std::move(sink);
}

void log_write(LogLevel level, std::string_view message) {
  if (level < log_level() || level == LogLevel::off) return;
  auto& state = sink_state();
  std::lock_guard lock(state.mutex);
  if (state.sink) {
    state.sink(level, message);
    return;
  }
  std::fprintf(stderr, "[%.*s] %.*s\n", static_cast<int>(log_level_name(level).size()), log_level_name(level).data(),
               static_cast<int>(message.size()), message.data());
}

}  // namespace engine::core
