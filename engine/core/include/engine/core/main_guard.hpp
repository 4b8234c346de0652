#pragma once
// The last guard of every tool's main: what escapes the body (a bug, or memory running out)
// becomes one "TOOL: error: ..." line and exit status 1, never "terminate called" and an abort.
// A crash caught here is still a bug to fix where it was thrown.

#include <cstdio>
#include <exception>
#include <new>
#include <string>

namespace engine::core {

template <typename Body>
int guarded_main(const char* tool, Body&& body) noexcept {
  try {
    return body();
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
