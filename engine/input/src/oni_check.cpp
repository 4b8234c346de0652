#include <engine/input/oni_check.hpp>

#include <engine/core/log.hpp>
#include <engine/core/process.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <system_error>

namespace engine::input {
namespace {

constexpr std::size_t kHeaderBytes = 24, kRecordHeaderBytes = 28;
/// Records in a recording: a long capture at 30 fps with two streams has under a million.
constexpr std::uint64_t kMaxRecords = 1u << 26;

std::uint32_t u32_at(const unsigned char* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

}  // namespace

core::Status oni_check(const std::filesystem::path& path) {
  const std::string name = path.string();
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) return core::fail(core::ErrorCode::io_error, "{}: cannot open: {}", name, std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
    return core::fail(core::ErrorCode::io_error, "{}: not a regular file", name);
  const std::uint64_t size = std::uint64_t(st.st_size);
  unsigned char head[kRecordHeaderBytes];
  auto read_at = [&](std::uint64_t offset, std::size_t bytes) {
    return ::pread(fd, head, bytes, off_t(offset)) == ssize_t(bytes);
  };
  if (size < kHeaderBytes || !read_at(0, kHeaderBytes) || std::memcmp(head, "NI10", 4) != 0)
    return core::fail(core::ErrorCode::parse_error, "{}: not an OpenNI recording (no NI10 header)", name);
  std::uint64_t offset = kHeaderBytes, records = 0;
  while (offset < size) {
    if (size - offset < kRecordHeaderBytes || !read_at(offset, kRecordHeaderBytes))
      return core::fail(core::ErrorCode::parse_error, "{}: byte {}: a record header cut short (the recording is truncated)", name, offset);
    if (std::memcmp(head, "NIR\0", 4) != 0)
      return core::fail(core::ErrorCode::parse_error, "{}: byte {}: not a record (no NIR mark)", name, offset);
    const std::uint64_t fields = u32_at(head + 12), payload = u32_at(head + 16);
    if (fields < kRecordHeaderBytes || fields + payload > size - offset)
      return core::fail(core::ErrorCode::parse_error, "{}: byte {}: a record of {} + {} bytes runs past the end ({} bytes)", name, offset,
                        fields, payload, size);
    offset += fields + payload;
    if (++records > kMaxRecords) return core::fail(core::ErrorCode::parse_error, "{}: more than {} records", name, kMaxRecords);
  }
  if (records == 0) return core::fail(core::ErrorCode::parse_error, "{}: a recording with no records", name);
  return {};
}

namespace {

std::filesystem::path find_probe() {
  std::error_code ec;
  auto usable = [&](const std::filesystem::path& p) { return !p.empty() && std::filesystem::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0; };
  if (const char* env = std::getenv("ENGINE_ONI_PROBE"); env && *env) return usable(env) ? std::filesystem::path(env) : std::filesystem::path();
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec && usable(self.parent_path() / "engine_oni_probe")) return self.parent_path() / "engine_oni_probe";
#ifdef ENGINE_ONI_PROBE_PATH
  if (usable(ENGINE_ONI_PROBE_PATH)) return ENGINE_ONI_PROBE_PATH;
#endif
  return {};
}

}  // namespace

core::Status oni_probe(const std::filesystem::path& path) {
  static const std::filesystem::path probe = find_probe();
  if (probe.empty()) {
    static bool warned = false;
    if (!warned) core::log_warn("engine_oni_probe not found (set ENGINE_ONI_PROBE): recordings are opened without a check of their frames");
    warned = true;
    return {};
  }
  // decoding runs at hundreds of frames a second; a minute plus a second per 10 MB is far beyond that
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  const double limit_s = 60.0 + (ec ? 0.0 : double(bytes) / 10e6);
  auto child = core::ChildProcess::spawn(probe, {probe.filename().string(), path.string()}, false, "/dev/null", "/dev/null");
  if (!child) {
    core::log_warn("{}: opened without a check of its frames: {}", path.string(), child.error().message);
    return {};
  }
  auto code = child->finish_within(limit_s);
  if (!code)
    return core::fail(core::ErrorCode::parse_error, "{}: damaged recording: OpenNI's file driver failed reading it in a check process ({})",
                      path.string(), code.error().message);
  if (*code == 3)
    return core::fail(core::ErrorCode::parse_error, "{}: damaged recording: a frame holds fewer bytes than its size says, or no pixels",
                      path.string());
  if (*code == 4)
    return core::fail(core::ErrorCode::parse_error, "{}: damaged recording: OpenNI's file driver reads none of its depth frames",
                      path.string());
  // 0: read to the end; 2: OpenNI refused the file, which the caller's own open reports with
  // OpenNI's reason; anything else is a crash the helper's runtime caught (a sanitizer's exit 1)
  if (*code != 0 && *code != 2)
    return core::fail(core::ErrorCode::parse_error, "{}: damaged recording: OpenNI's file driver failed reading it in a check process (exit {})",
                      path.string(), *code);
  return {};
}

}  // namespace engine::input
