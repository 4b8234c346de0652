#pragma once
// The nesting depth of a JSON document, measured before a parser sees it: nlohmann and tinygltf
// build (and tinygltf walks) the tree recursively, so a file of a million '[' would otherwise
// recurse past the stack.

#include <cstddef>
#include <optional>
#include <string_view>

namespace engine::assets::detail {

/// The 1-based line where `text` first nests arrays/objects deeper than `max_depth`, or nullopt.
/// Brackets inside strings (with their escapes) do not count; malformed JSON is left to the parser.
inline std::optional<int> json_too_deep(std::string_view text, int max_depth) {
  int depth = 0, line = 1;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (in_string) {
      if (c == '\\') ++i;  // the escaped character cannot end the string
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return line;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return std::nullopt;
}

}  // namespace engine::assets::detail
