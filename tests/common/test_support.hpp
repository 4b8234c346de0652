#pragma once
// Shared test helpers: where the real data is, and a skip with a clear message when it is absent.

#include <engine/core/fs.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace engine::test {

/// The real data folder: $ENGINE_DATA_DIR, else the configured ../shared/data, or empty when absent.
std::filesystem::path data_dir();

/// Source tree root, as set by ctest.
std::filesystem::path source_dir();

/// A fresh, empty temporary folder unique to the running test.
std::filesystem::path temp_dir();

/// Says that part of a test was not checked (an optional data folder or file is absent): a line
/// "[ PARTIAL  ] what" on the output and a `skipped` property in the test's XML record. A test that
/// checks nothing at all skips with GTEST_SKIP() << reason instead.
void report_partial_skip(const std::string& what);

/// What a tool run printed and how it ended.
struct ToolRun {
  int rc = -1;            ///< exit status; -1 when a signal ended it (a crash)
  int signal = 0;         ///< the signal, when one did
  std::string out, err;   ///< standard output and errors
};

/// Runs `program` with an argument vector (no shell), no input, output and errors captured.
ToolRun run_tool(const std::filesystem::path& program, const std::vector<std::string>& args);

}  // namespace engine::test

/// Skips the current test when the real-data subfolder `sub` is absent.
#define ENGINE_REQUIRE_DATA(var, sub)                                                               \
  const std::filesystem::path var = ::engine::test::data_dir() / (sub);                             \
  if (::engine::test::data_dir().empty() || !std::filesystem::exists(var))                          \
  GTEST_SKIP() << "real data folder '" << (sub)                                                     \
               << "' not found (set ENGINE_DATA_DIR or place ../shared/data next to the project)"
