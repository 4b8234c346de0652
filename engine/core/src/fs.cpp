#include <engine/core/fs.hpp>

#include <fnmatch.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <vector>

namespace engine::core {

namespace {

// What a stat says a path is, for messages: "a directory", "a FIFO", ...
const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

Status check_stat(const std::filesystem::path& path, const struct stat& st, std::uint64_t max_bytes) {
  if (!S_ISREG(st.st_mode))
    return fail(ErrorCode::io_error, "{}: is {}, not a regular file", path.string(), kind_of(st.st_mode));
  if (std::uint64_t(st.st_size) > max_bytes)
    return fail(ErrorCode::io_error, "{}: is {} bytes, over the {}-byte limit", path.string(), std::uint64_t(st.st_size), max_bytes);
  return {};
}

Status stat_error(const std::filesystem::path& path, int err) {
  if (err == ENOENT || err == ENOTDIR) return fail(ErrorCode::not_found, "{}: no such file", path.string());
  return fail(ErrorCode::io_error, "{}: cannot open: {}", path.string(), std::strerror(err));
}

// Closes a descriptor on every path out of a function.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

// The process's umask without changing it (umask(2) can only be read by setting it, which would
// race with other threads creating files): Linux reports it in /proc/self/status.
mode_t current_umask() {
  static mode_t mask = [] {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
      if (line.rfind("Umask:", 0) == 0) return mode_t(std::strtoul(line.c_str() + 6, nullptr, 8) & 0777);
    return mode_t(022);
  }();
  return mask;
}

}  // namespace

std::error_code write_all(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return {n < 0 ? errno : EIO, std::system_category()};
    bytes.remove_prefix(std::size_t(n));
  }
  return {};
}

Status check_regular_file(const std::filesystem::path& path, std::uint64_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return stat_error(path, errno);
  return check_stat(path, st, max_bytes);
}

Result<std::string> read_file(const std::filesystem::path& path, std::uint64_t max_bytes) {
  // stat first, so a device is refused before it is opened (opening some has side effects), and
  // fstat after, on what was actually opened; O_NONBLOCK so that a FIFO never blocks the open
  ENGINE_TRY_STATUS(check_regular_file(path, max_bytes));
  Fd f{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK)};
  if (f.fd < 0) return unexpected(stat_error(path, errno).error());
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) return fail(ErrorCode::io_error, "{}: cannot stat: {}", path.string(), std::strerror(errno));
  ENGINE_TRY_STATUS(check_stat(path, st, max_bytes));
  // one pass into a buffer sized from the file (a stringstream grows by doubling and then copies
  // the whole text once more: most of a cold `mosearch query` on a 13 MB index)
  std::string out;
  out.resize(std::size_t(st.st_size));
  std::size_t have = 0;
  for (;;) {
    if (have == out.size()) {
      if (out.size() >= max_bytes) {  // the file grew while being read: refuse rather than read on
        char probe;
        ssize_t n = ::read(f.fd, &probe, 1);
        if (n == 0) break;
        return fail(ErrorCode::io_error, "{}: grew past the {}-byte limit while being read", path.string(), max_bytes);
      }
      out.resize(std::size_t(std::min<std::uint64_t>(max_bytes, std::max<std::uint64_t>(out.size() * 2, 1 << 16))));
    }
    ssize_t n = ::read(f.fd, out.data() + have, out.size() - have);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return fail(ErrorCode::io_error, "{}: read failed: {}", path.string(), std::strerror(errno));
    if (n == 0) break;
    have += std::size_t(n);
  }
  out.resize(have);
  return out;
}

Result<TempFile> temp_file_beside(const std::filesystem::path& target) {
  const std::string name = target.filename().string();
  if (name.empty() || name == "." || name == "..")
    return fail(ErrorCode::invalid_argument, "{}: names a folder, not a file to write", target.string());
  mode_t mode = 0666 & ~current_umask();
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode))
      return fail(ErrorCode::io_error, "{}: is {}; refusing to replace it with a file", target.string(), kind_of(st.st_mode));
    mode = st.st_mode & 07777;
  }
  const std::filesystem::path dir = target.parent_path().empty() ? std::filesystem::path(".") : target.parent_path();
  // beside the target, so the rename stays in one file system; the name is cut to fit NAME_MAX
  std::string temp_name(1, '.');
  temp_name.append(name, 0, 200).append(".XXXXXX");
  std::string tmpl = (dir / temp_name).string();
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  int fd = ::mkostemp(buf.data(), O_CLOEXEC);  // O_CREAT | O_EXCL: a new file, never through a link
  if (fd < 0)
    return fail(ErrorCode::io_error, "{}: cannot create a temp file in {}: {}", target.string(), dir.string(), std::strerror(errno));
  if (::fchmod(fd, mode) != 0) {
    int err = errno;
    ::close(fd);
    ::unlink(buf.data());
    return fail(ErrorCode::io_error, "{}: cannot set permissions: {}", target.string(), std::strerror(err));
  }
  return TempFile{buf.data(), fd};
}

Status write_file_atomic(const std::filesystem::path& path, std::string_view bytes) {
  auto tmp = temp_file_beside(path);
  if (!tmp) return unexpected(tmp.error());
  Fd f{tmp->fd};
  auto abandon = [&](std::string_view what, int err) -> Status {
    if (f.fd >= 0) ::close(f.fd), f.fd = -1;
    ::unlink(tmp->path.c_str());
    return fail(ErrorCode::io_error, "{}: {}: {}; the old file is unchanged", path.string(), what, std::strerror(err));
  };
  if (auto err = write_all(f.fd, bytes)) return abandon("write failed", err.value());
  if (::fsync(f.fd) != 0 && errno != EINVAL && errno != EROFS) return abandon("write failed", errno);
  const int fd = f.fd;
  f.fd = -1;
  if (::close(fd) != 0) return abandon("write failed", errno);
  if (::rename(tmp->path.c_str(), path.c_str()) != 0) return abandon("cannot rename the temp file over it", errno);
  return {};
}

bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  struct stat sa {}, sb {};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

Status refuse_output_over_input(const std::filesystem::path& out, std::span<const std::filesystem::path> inputs,
                                std::string_view option) {
  for (const auto& in : inputs)
    if (same_file(out, in))
      return fail(ErrorCode::invalid_argument, "{} {} is the same file as the input {}: refusing to overwrite an input", option,
                  out.string(), in.string());
  return {};
}

Status output_folder_make(const std::filesystem::path& dir, std::string_view option) {
  std::error_code ec;
  if (std::filesystem::is_directory(dir, ec)) return {};
  const auto st = std::filesystem::symlink_status(dir, ec);
  if (std::filesystem::is_symlink(st)) {
    std::error_code rc;
    const auto to = std::filesystem::read_symlink(dir, rc);
    return fail(ErrorCode::io_error, "{} {}: cannot make the folder: it is a link to {}, which is not a folder", option, dir.string(),
                rc ? std::string("nothing readable") : to.string());
  }
  if (std::filesystem::exists(st))
    return fail(ErrorCode::io_error, "{} {}: cannot make the folder: a file has that name", option, dir.string());
  ec.clear();
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir, ec))
    return fail(ErrorCode::io_error, "{} {}: cannot make the folder: {}", option, dir.string(), ec ? ec.message() : "it is not a folder");
  return {};
}

Status output_file_check(const std::filesystem::path& out, std::span<const std::filesystem::path> inputs, std::string_view option) {
  std::error_code ec;
  if (std::filesystem::is_directory(out, ec)) return fail(ErrorCode::invalid_argument, "{}: {} is a folder", option, out.string());
  const auto parent = out.parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
    return fail(ErrorCode::not_found, "{}: {}: no such folder", option, parent.string());
  return refuse_output_over_input(out, inputs, option);
}

Status refuse_inputs_among_outputs(const std::filesystem::path& out_dir, std::span<const std::filesystem::path> inputs,
                                   std::span<const std::string_view> written, std::string_view option) {
  std::error_code ec;
  const auto out = std::filesystem::weakly_canonical(out_dir, ec);
  if (ec) return {};
  for (const auto& in : inputs) {
    if (in.empty() || !std::filesystem::exists(in, ec)) continue;
    const auto path = std::filesystem::weakly_canonical(in, ec);
    if (ec) continue;
    const auto rel = path.lexically_relative(out);
    if (rel.empty() || *rel.begin() == "..") continue;
    for (std::string_view pattern : written)
      if (::fnmatch(std::string(pattern).c_str(), rel.c_str(), 0) == 0)
        return fail(ErrorCode::invalid_argument, "{} {} holds the input {} under a name this run writes there ({}): refusing to overwrite an input",
                    option, out_dir.string(), in.string(), pattern);
  }
  return {};
}

std::filesystem::path shared_data_dir(const std::filesystem::path& fallback) {
  std::error_code ec;
  std::filesystem::path p = fallback;
  if (const char* env = std::getenv("ENGINE_DATA_DIR"); env && *env) p = env;
  if (std::filesystem::is_directory(p, ec)) return std::filesystem::weakly_canonical(p, ec);
  return {};
}

std::filesystem::path assets_dir() {
  if (const char* env = std::getenv("ENGINE_ASSETS_DIR"); env && *env) return env;
#ifdef ENGINE_DEFAULT_ASSETS_DIR
  return ENGINE_DEFAULT_ASSETS_DIR;
#else
  return "assets";
#endif
}

}  // namespace engine::core
