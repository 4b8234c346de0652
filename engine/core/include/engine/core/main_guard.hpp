#pragma once
// The last guard of every tool's main: what escapes the body (a bug, or memory running out)
// becomes one "TOOL: error: ..." line and exit status 1, never "terminate called" and an abort.
// A crash caught here is still a bug to fix where it was thrown. Standard output is flushed and
// checked before the exit status is returned.

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <string>

namespace engine::core {

/// Standard output flushed and checked: a tool whose results could not all be written (a full
/// disk, `> /dev/full`, a closed stdout) did not succeed, whatever its body returned.
inline int flushed_stdout(const char* tool, int status) noexcept {
  errno = 0;
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::fprintf(stderr, "%s: error: writing standard output: %s\n", tool, errno ? std::strerror(errno) : "write error");
    return status == 0 ? 1 : status;
  }
  return status;
}

template <typename Body>
int guarded_main(const char* tool, Body&& body) noexcept {
  try {
    return flushed_stdout(tool, body());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: error: out of memory\n", tool);
  } catch (const std::exception& e) {
    std::string what = e.what();
    if (what.size() > 300) what = what.substr(0, 300) + "...";
    for (auto& c : what)
      if (static_cast<unsigned char>(c) < 0x20) c = ' ';
    std::fprintf(stderr, "%s: error: internal: %s\n", tool, what.c_str());
  } catch (...) {
    std::fprintf(stderr, "%s: error: internal: unknown exception\n", tool);
  }
  return 1;
}

}  // namespace engine::core
