#pragma once
// labels.csv files: columns `file,class` at least (others kept by name), quoted fields allowed,
// `file` relative to the csv's folder. Used for the motion library, real datasets and indexes.

#include <engine/core/result.hpp>

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace engine::assets {

struct LabelRow {
  std::filesystem::path file;  ///< resolved: csv folder / file
  std::string label;           ///< the `class` column
  std::map<std::string, std::string> columns;  ///< every column by name (including file and class)
  int line = 0;
};

/// RFC-4180-style CSV rows (quotes, doubled quotes, CRLF). Error names the line of a bad quote.
/// `row_lines`, when given, receives the line each row starts on.
core::Result<std::vector<std::vector<std::string>>> csv_parse(std::string_view text, const std::string& file_name,
                                                              std::vector<int>* row_lines = nullptr);

/// labels.csv text; `csv_path` names it in errors and is the folder `file` entries are relative to.
/// The label and every column but `file` are kept as names (text.hpp: name_sanitize); `file` is
/// kept as written, a path (it may be in the file system's own encoding).
core::Result<std::vector<LabelRow>> labels_parse(std::string_view text, const std::filesystem::path& csv_path);
core::Result<std::vector<LabelRow>> labels_load(const std::filesystem::path& csv_path);

/// Rows of the nearest labels.csv (the file's folder, then up to two parents) that name `file`
/// (several for a recording of several actions); none when no labels.csv there names it. A
/// labels.csv on the way that cannot be read is an error, not a file without labels.
core::Result<std::vector<LabelRow>> labels_for_file(const std::filesystem::path& file);

}  // namespace engine::assets
