#include "oni_check.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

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

}  // namespace engine::input
