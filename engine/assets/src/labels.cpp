#include <engine/assets/labels.hpp>
#include <engine/assets/limits.hpp>
#include <engine/assets/text.hpp>
#include <engine/core/fs.hpp>


namespace engine::assets {
namespace {

/// A field without the spaces and tabs around it ("walk.bvh , walk" names walk.bvh).
std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

core::Result<std::vector<std::vector<std::string>>> csv_parse(std::string_view text, const std::string& file,
                                                              std::vector<int>* row_lines) {
  std::vector<std::vector<std::string>> rows;
  if (row_lines) row_lines->clear();
  text = core::without_bom(text);
  int row_line = 1;  // where the row being read started
  std::vector<std::string> row;
  std::string field;
  bool quoted = false, field_started = false;
  int line = 1, quote_line = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') field += '"', ++i;
        else quoted = false;
      } else {
        if (c == '\n') ++line;
        field += c;
      }
      continue;
    }
    if (c == '"' && field.empty()) {
      quoted = true;
      field_started = true;
      quote_line = line;
    } else if (c == ',') {
      row.push_back(std::move(field));
      field.clear();
      field_started = true;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      if (field_started || !field.empty() || !row.empty()) {
        row.push_back(std::move(field));
        rows.push_back(std::move(row));
        if (row_lines) row_lines->push_back(row_line);
      }
      row.clear();
      field.clear();
      field_started = false;
      ++line;
      row_line = line;
    } else {
      field += c;
      field_started = true;
    }
  }
  if (quoted) return core::fail(core::ErrorCode::parse_error, "{}:{}: unterminated quoted field", file, quote_line);
  if (field_started || !field.empty() || !row.empty()) {
    row.push_back(std::move(field));
    rows.push_back(std::move(row));
    if (row_lines) row_lines->push_back(row_line);
  }
  return rows;
}

core::Result<std::vector<LabelRow>> labels_parse(std::string_view text, const std::filesystem::path& csv_path) {
  const std::string file = csv_path.string();
  std::vector<int> lines;
  auto rows = csv_parse(text, file, &lines);
  if (!rows) return core::unexpected(rows.error());
  std::vector<LabelRow> out;
  if (rows->empty()) return core::fail(core::ErrorCode::parse_error, "{}: empty labels file", file);
  // every row keeps every column by name: the header's size multiplies the memory of each row
  if ((*rows)[0].size() > kMaxLabelColumns)
    return core::fail(core::ErrorCode::parse_error, "{}:{}: {} columns (at most {})", file, lines[0], (*rows)[0].size(),
                      kMaxLabelColumns);
  std::vector<std::string> header;
  for (const auto& h : (*rows)[0]) {
    if (h.size() > kMaxLabelColumnName)
      return core::fail(core::ErrorCode::parse_error, "{}:{}: column name '{}' is over {} bytes", file, lines[0], excerpt(h),
                        kMaxLabelColumnName);
    header.push_back(name_sanitize(trimmed(h)));
  }
  int file_col = -1, class_col = -1;
  for (std::size_t i = 0; i < header.size(); ++i) {
    for (std::size_t k = 0; k < i; ++k)
      if (!header[i].empty() && header[k] == header[i])
        return core::fail(core::ErrorCode::parse_error, "{}:{}: column '{}' appears twice", file, lines[0], excerpt(header[i]));
    if (header[i] == "file") file_col = int(i);
    if (header[i] == "class") class_col = int(i);
  }
  if (file_col < 0 || class_col < 0)
    return core::fail(core::ErrorCode::parse_error, "{}:{}: labels need columns 'file' and 'class'", file, lines[0]);
  for (std::size_t r = 1; r < rows->size(); ++r) {
    const auto& row = (*rows)[r];
    if (row.size() == 1 && row[0].empty()) continue;
    if (row.size() != header.size())
      return core::fail(core::ErrorCode::parse_error, "{}:{}: expected {} fields, found {}", file, lines[r], header.size(),
                        row.size());
    const std::string name(trimmed(row[std::size_t(file_col)]));
    if (name.find('\0') != std::string::npos)
      return core::fail(core::ErrorCode::parse_error, "{}:{}: file name '{}' holds a NUL byte", file, lines[r], excerpt(name));
    if (name.empty()) return core::fail(core::ErrorCode::parse_error, "{}:{}: empty file name", file, lines[r]);
    LabelRow lr;
    lr.file = csv_path.parent_path() / name;
    lr.label = name_sanitize(trimmed(row[std::size_t(class_col)]));
    if (lr.label.empty()) return core::fail(core::ErrorCode::parse_error, "{}:{}: '{}' has an empty class", file, lines[r], excerpt(name));
    lr.line = lines[r];
    for (std::size_t i = 0; i < header.size(); ++i)
      lr.columns[header[i]] = int(i) == file_col ? name : name_sanitize(trimmed(row[i]));
    out.push_back(std::move(lr));
  }
  return out;
}

core::Result<std::vector<LabelRow>> labels_load(const std::filesystem::path& csv_path) {
  auto text = core::read_file(csv_path);
  if (!text) return core::unexpected(text.error());
  return labels_parse(*text, csv_path);
}

core::Result<std::vector<LabelRow>> labels_for_file(const std::filesystem::path& file) {
  std::error_code ec;
  auto target = std::filesystem::weakly_canonical(file, ec);
  auto dir = target.parent_path();
  for (int up = 0; up < 3 && !dir.empty(); ++up, dir = dir.parent_path()) {
    auto csv = dir / "labels.csv";
    if (!std::filesystem::exists(csv, ec)) continue;
    auto rows = labels_load(csv);
    if (!rows) return core::unexpected(rows.error());
    std::vector<LabelRow> hits;
    for (auto& r : *rows)
      if (std::filesystem::weakly_canonical(r.file, ec) == target) hits.push_back(r);
    if (!hits.empty()) return hits;
  }
  return std::vector<LabelRow>{};
}

}  // namespace engine::assets
