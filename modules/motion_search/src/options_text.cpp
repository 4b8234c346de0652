#include <motion_search/options_text.hpp>

#include <engine/assets/text.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>

namespace motion_search {

namespace {
using engine::core::ErrorCode;
using engine::core::fail;

// The comma-separated items of `text`, empty ones left out.
std::vector<std::string> items_of(std::string_view text) {
  std::vector<std::string> out;
  std::stringstream ss{std::string(text)};
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

// A whole item's number: finite, nothing after it.
bool number_of(const std::string& text, double& v) {
  const char* s = text.c_str();
  char* end = nullptr;
  errno = 0;
  v = std::strtod(s, &end);
  return end != s && *end == '\0' && errno != ERANGE && std::isfinite(v);
}
}  // namespace

engine::core::Result<std::vector<TimeConfidence>> time_confidence_parse(std::string_view text, std::string_view option) {
  std::vector<TimeConfidence> out;
  for (const auto& item : items_of(text)) {
    TimeConfidence tc;
    char dash = 0, eq = 0;
    std::istringstream is(item);
    std::string rest;
    const bool read = bool(is >> tc.begin_s >> dash >> tc.end_s >> eq >> tc.weight) && !(is >> rest);
    if (!read || dash != '-' || eq != '=' || !std::isfinite(tc.begin_s) || !std::isfinite(tc.end_s) || tc.end_s < tc.begin_s ||
        !(tc.weight >= 0 && tc.weight <= 1))
      return fail(ErrorCode::invalid_argument, "{}: '{}' is not A-B=W with A <= B and W in [0, 1]", option,
                  engine::assets::excerpt(item));
    out.push_back(tc);
  }
  return out;
}

engine::core::Status part_confidence_parse(std::string_view text, std::array<float, kParts>& out, std::string_view option) {
  for (const auto& item : items_of(text)) {
    const auto eq = item.find('=');
    const auto part = part_parse(item.substr(0, eq));
    double w = -1;
    if (!part || eq == std::string::npos || !number_of(item.substr(eq + 1), w) || w < 0 || w > 1)
      return fail(ErrorCode::invalid_argument,
                  "{}: '{}' is not PART=W (parts: head, torso, left_arm, right_arm, left_leg, right_leg; W in [0, 1])", option,
                  engine::assets::excerpt(item));
    out[std::size_t(*part)] = float(w);
  }
  return {};
}

}  // namespace motion_search
