#include <engine/core/fs.hpp>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <unistd.h>

namespace engine::core {

Result<std::string> read_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return fail(ErrorCode::not_found, "{}: no such file", path.string());
  if (std::filesystem::is_directory(path, ec)) return fail(ErrorCode::io_error, "{}: is a directory", path.string());
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(ErrorCode::io_error, "{}: cannot open: {}", path.string(), std::strerror(errno));
  // one pass into a buffer sized from the file (a stringstream grows by doubling and then copies
  // the whole text once more: most of a cold `mosearch query` on a 13 MB index)
  std::string out;
  if (auto size = std::filesystem::file_size(path, ec); !ec) out.reserve(std::size_t(size));
  char chunk[1 << 16];
  while (in.read(chunk, sizeof(chunk)) || in.gcount() > 0) out.append(chunk, std::size_t(in.gcount()));
  if (in.bad()) return fail(ErrorCode::io_error, "{}: read failed", path.string());
  return out;
}

Status write_file_atomic(const std::filesystem::path& path, std::string_view bytes) {
  auto tmp = path;
  tmp += ".tmp." + std::to_string(::getpid());
  {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) return fail(ErrorCode::io_error, "{}: cannot create: {}", tmp.string(), std::strerror(errno));
    bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    ok = (std::fflush(f) == 0) && ok;
    ok = (::fsync(::fileno(f)) == 0 || errno == EINVAL) && ok;
    ok = (std::fclose(f) == 0) && ok;
    if (!ok) {
      std::remove(tmp.c_str());
      return fail(ErrorCode::io_error, "{}: write failed: {}", path.string(), std::strerror(errno));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    return fail(ErrorCode::io_error, "{}: rename failed: {}", path.string(), ec.message());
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
