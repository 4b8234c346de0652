#pragma once
// ENGINE_ASSERT is for internal invariants only, never for input data (that gets a Result).
// It stays on in release builds: a broken invariant throws core::FatalError with the message.

#include <engine/core/error.hpp>

#include <string>

namespace engine::core {
[[noreturn]] void assert_fail(const char* condition, const std::string& message, const char* file, int line);
}

#define ENGINE_ASSERT(cond, msg)                                                \
  do {                                                                          \
    if (!(cond)) ::engine::core::assert_fail(#cond, (msg), __FILE__, __LINE__); \
  } while (0)

#ifndef NDEBUG
#define ENGINE_DEBUG_ASSERT(cond, msg) ENGINE_ASSERT(cond, msg)
#else
#define ENGINE_DEBUG_ASSERT(cond, msg) \
  do {                                 \
  } while (0)
#endif
