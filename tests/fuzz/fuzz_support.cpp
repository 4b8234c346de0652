#include "fuzz_support.hpp"

#include <engine/assets/text.hpp>
#include <engine/core/log.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace engine::fuzz {
namespace {

[[noreturn]] void broken(std::string_view what, std::string_view text) {
  std::fprintf(stderr, "fuzz check failed: %.*s: '%s'\n", int(what.size()), what.data(), assets::excerpt(text, 300).c_str());
  std::abort();
}

}  // namespace

void quiet_logs() {
  core::log_set_sink([](core::LogLevel, std::string_view message) { check_text(message, "log line"); });
}

void check_text(std::string_view text, std::string_view what) {
  if (text.size() > 1000) broken(std::string(what) + " longer than 1000 bytes", text);
  if (!assets::utf8_valid(text)) broken(std::string(what) + " not UTF-8", text);
  for (char c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) broken(std::string(what) + " holds a control character", text);
}

void check_error(const core::Error& error, std::string_view file_name, std::string_view other_file_name) {
  const std::string& m = error.message;
  check_text(m, "error message");
  auto starts = [&](std::string_view name) {
    return !name.empty() && m.size() > name.size() && m.compare(0, name.size(), name) == 0 && m[name.size()] == ':';
  };
  if (!starts(file_name) && !starts(other_file_name)) broken("error message does not start with the file name", m);
}

void check_name(std::string_view name) {
  if (assets::name_sanitize(name) != name) broken("name not printable UTF-8", name);
}

std::pair<std::string_view, std::optional<std::string_view>> split_at_nul(std::string_view bytes) {
  auto nul = bytes.find('\0');
  if (nul == std::string_view::npos) return {bytes, std::nullopt};
  return {bytes.substr(0, nul), bytes.substr(nul + 1)};
}

}  // namespace engine::fuzz
