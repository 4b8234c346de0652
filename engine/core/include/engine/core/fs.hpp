#pragma once
// File helpers shared by every reader and writer: whole-file reads with a clear error, and
// atomic writes (temp file in the same folder, then rename) so a crash never leaves half a file.

#include <engine/core/result.hpp>

#include <filesystem>
#include <span>
#include <string>
#include <string_view>

namespace engine::core {

Result<std::string> read_file(const std::filesystem::path& path);

/// Writes bytes to `path` through `path.tmp.<pid>` and a rename.
Status write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

/// The real-data folder: $ENGINE_DATA_DIR when set (empty if it does not exist), else `fallback`
/// (../shared/data relative to the working directory by default). Empty when none exists.
std::filesystem::path shared_data_dir(const std::filesystem::path& fallback = "../shared/data");

/// The project's own assets folder ($ENGINE_ASSETS_DIR, else <source>/assets as built).
std::filesystem::path assets_dir();

}  // namespace engine::core
