#pragma once
// Text that comes from a file but goes somewhere else: into an error message, a log line, a name
// that JSON writers and terminals print. Input files may hold any bytes (Latin-1 names, binary
// garbage); what leaves the importers is valid UTF-8 without control characters.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace engine::core {

/// True when `text` is well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
bool utf8_valid(std::string_view text);

/// A name as the importers keep it: valid UTF-8 characters as they are; every byte that is not part
/// of one, and every control character (C0, DEL), as the four characters `\xNN`. Distinct inputs
/// stay distinct, and valid printable names are unchanged.
std::string name_sanitize(std::string_view text);

/// Offending input quoted for an error message: sanitized like a name and cut after `max_chars`
/// characters (then "..." is appended), so a message stays one short printable line.
std::string excerpt(std::string_view text, std::size_t max_chars = 40);

/// A CSV field (RFC 4180): as it is, or quoted with its quotes doubled when it holds a comma, a
/// quote or a line break.
std::string csv_field(std::string_view s);

/// A count and its noun for a message: "1 clip", "3 clips" (`plural`, else the noun and an "s").
std::string counted(std::size_t n, std::string_view noun, std::string_view plural = {});

/// Text without the UTF-8 byte-order mark a file may begin with (Windows editors and spreadsheets
/// write one); the text parsers read what follows it.
inline std::string_view without_bom(std::string_view text) {
  return text.starts_with("\xEF\xBB\xBF") ? text.substr(3) : text;
}

/// FNV-1a, 64 bits: the checksum our binary files (motion index, body-part forest) end with.
std::uint64_t fnv1a64(std::string_view bytes);

}  // namespace engine::core
