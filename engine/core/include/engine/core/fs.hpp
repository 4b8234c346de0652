#pragma once
// File helpers shared by every reader and writer.
//
// Reads refuse what is not a regular file (a folder with a model's extension, a FIFO that would
// block forever, a link to /dev/zero that would never end) and files over a size limit, before
// reading a byte. Writes are atomic: a uniquely named temp file in the target folder, opened
// exclusively (never through an existing name or link), every write and the close checked, then
// renamed over the target; a failed write leaves the old file as it was and no temp file behind.

#include <engine/core/result.hpp>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <system_error>

namespace engine::core {

/// The largest file read_file accepts by default (motion libraries, indexes and models are far smaller).
inline constexpr std::uint64_t kMaxReadBytes = std::uint64_t(1) << 30;

/// The whole file, or an error naming it: missing, not a regular file, larger than `max_bytes`,
/// unreadable.
Result<std::string> read_file(const std::filesystem::path& path, std::uint64_t max_bytes = kMaxReadBytes);

/// Checks, without reading, that `path` names a regular file (following links) of at most
/// `max_bytes`, for code that hands a path to a library that opens it itself.
Status check_regular_file(const std::filesystem::path& path, std::uint64_t max_bytes = kMaxReadBytes);

/// Writes bytes to `path` through `.NAME.XXXXXX` in the same folder and a rename. An existing
/// target keeps its permission bits; a new one gets 0666 less the umask.
Status write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

/// Writes every byte to the descriptor `fd` (a file, a pipe), through short writes and EINTR: no
/// error, or the one that stopped it (EIO for a write that wrote nothing). The one write loop of
/// write_file_atomic and ChildProcess::write.
std::error_code write_all(int fd, std::string_view bytes);

/// A new, empty, uniquely named file beside `target` (".NAME.XXXXXX", created exclusively, never
/// through a link), with the permissions write_file_atomic gives `target`. The caller closes `fd`
/// and renames or removes the file.
struct TempFile {
  std::filesystem::path path;
  int fd = -1;
};
Result<TempFile> temp_file_beside(const std::filesystem::path& target);

/// True when both paths exist and are the same file (same device and inode, through links).
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

/// An error when the output `out` is the same file as one of `inputs` (writing it would destroy
/// the input); `option` names the output in the message (e.g. "--out").
Status refuse_output_over_input(const std::filesystem::path& out, std::span<const std::filesystem::path> inputs,
                                std::string_view option = "output");

/// An output folder made if missing (with its parents), or an error that says why not: a file
/// or a link to nothing has that name, or the system's reason.
Status output_folder_make(const std::filesystem::path& dir, std::string_view option = "output");

/// An output file a tool will write at the end of a long run, checked before the run: not a
/// folder, in a folder that exists, and not one of `inputs` (refuse_output_over_input).
Status output_file_check(const std::filesystem::path& out, std::span<const std::filesystem::path> inputs,
                         std::string_view option = "output");

/// An error when one of `inputs` lies in the output folder `out_dir` (or below it) under a name
/// the run writes there: `written` holds those names relative to `out_dir`, as fnmatch(3)
/// patterns (`frame_*.png`, `depth_replay/*`). A tool that writes frames, videos and results
/// into a folder checks this first, so that a recording named results.json in that folder is
/// not replaced by the results. Inputs that do not exist are skipped.
Status refuse_inputs_among_outputs(const std::filesystem::path& out_dir, std::span<const std::filesystem::path> inputs,
                                   std::span<const std::string_view> written, std::string_view option = "--out");

/// The real-data folder: $ENGINE_DATA_DIR when set (empty if it does not exist), else `fallback`
/// (../shared/data relative to the working directory by default). Empty when none exists.
std::filesystem::path shared_data_dir(const std::filesystem::path& fallback = "../shared/data");

/// The project's own assets folder ($ENGINE_ASSETS_DIR, else <source>/assets as built).
std::filesystem::path assets_dir();

}  // namespace engine::core
