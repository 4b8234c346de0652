#include <engine/assets/labels.hpp>
#include <engine/core/fs.hpp>

namespace engine::assets {

core::Result<std::vector<std::vector<std::string>>> csv_parse(std::string_view text, const std::string& file) {
  std::vector<std::vector<std::string>> rows;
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
      }
      row.clear();
      field.clear();
      field_started = false;
      ++line;
    } else {
      field += c;
      field_started = true;
    }
  }
  if (quoted) return core::fail(core::ErrorCode::parse_error, "{}:{}: unterminated quoted field", file, quote_line);
  if (field_started || !field.empty() || !row.empty()) {
    row.push_back(std::move(field));
    rows.push_back(std::move(row));
  }
  return rows;
}

core::Result<std::vector<LabelRow>> labels_load(const std::filesystem::path& csv_path) {
  auto text = core::read_file(csv_path);
  if (!text) return core::unexpected(text.error());
  auto rows = csv_parse(*text, csv_path.string());
  if (!rows) return core::unexpected(rows.error());
  std::vector<LabelRow> out;
  if (rows->empty()) return core::fail(core::ErrorCode::parse_error, "{}: empty labels file", csv_path.string());
  const auto& header = (*rows)[0];
  int file_col = -1, class_col = -1;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "file") file_col = int(i);
    if (header[i] == "class") class_col = int(i);
  }
  if (file_col < 0 || class_col < 0)
    return core::fail(core::ErrorCode::parse_error, "{}:1: labels need columns 'file' and 'class'", csv_path.string());
  for (std::size_t r = 1; r < rows->size(); ++r) {
    const auto& row = (*rows)[r];
    if (row.size() == 1 && row[0].empty()) continue;
    if (row.size() != header.size())
      return core::fail(core::ErrorCode::parse_error, "{}: row {}: expected {} fields, found {}", csv_path.string(), r + 1,
                        header.size(), row.size());
    LabelRow lr;
    lr.file = csv_path.parent_path() / row[std::size_t(file_col)];
    lr.label = row[std::size_t(class_col)];
    lr.line = int(r + 1);
    for (std::size_t i = 0; i < header.size(); ++i) lr.columns[header[i]] = row[i];
    out.push_back(std::move(lr));
  }
  return out;
}

std::vector<LabelRow> labels_for_file(const std::filesystem::path& file) {
  std::error_code ec;
  auto target = std::filesystem::weakly_canonical(file, ec);
  auto dir = target.parent_path();
  for (int up = 0; up < 3 && !dir.empty(); ++up, dir = dir.parent_path()) {
    auto csv = dir / "labels.csv";
    if (!std::filesystem::exists(csv, ec)) continue;
    auto rows = labels_load(csv);
    if (!rows) continue;
    std::vector<LabelRow> hits;
    for (auto& r : *rows)
      if (std::filesystem::weakly_canonical(r.file, ec) == target) hits.push_back(r);
    if (!hits.empty()) return hits;
  }
  return {};
}

}  // namespace engine::assets
