#include <engine/core/cli_checks.hpp>
#include <engine/core/main_guard.hpp>

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

using namespace engine::core;

TEST(MainGuard, WhatEscapesBecomesOneErrorLineAndExitOne) {
  testing::internal::CaptureStderr();
  int rc = guarded_main("tool", []() -> int { throw std::runtime_error("vector::_M_range_check: __n (which is 7)\n"); });
  std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, 1);
  EXPECT_EQ(err, "tool: error: internal: vector::_M_range_check: __n (which is 7) \n");
  testing::internal::CaptureStderr();
  rc = guarded_main("tool", []() -> int { throw std::bad_alloc(); });
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "tool: error: out of memory\n");
  EXPECT_EQ(rc, 1);
  testing::internal::CaptureStderr();
  rc = guarded_main("tool", []() -> int { throw 42; });
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "tool: error: internal: unknown exception\n");
  EXPECT_EQ(rc, 1);
  EXPECT_EQ(guarded_main("tool", [] { return 7; }), 7);  // a normal exit status passes through
}

TEST(CliChecks, NumbersOutsideTheRangeAndNonFiniteAreRefused) {
  auto check = [](const CLI::Validator& v, std::string text) { return v(text); };  // "" when accepted
  const auto f = finite_in(0.5, 10);
  for (const char* ok : {"0.5", "10", "2", "3e0"}) EXPECT_EQ(check(f, ok), "") << ok;
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "1e999", "0.49", "11", "", "2x", "0x", " "}) EXPECT_NE(check(f, bad), "") << bad;
  const auto w = whole_in(-1, 64);
  for (const char* ok : {"-1", "0", "64"}) EXPECT_EQ(check(w, ok), "") << ok;
  for (const char* bad : {"-2", "65", "1.5", "1e3", "99999999999999999999", "abc", ""}) EXPECT_NE(check(w, bad), "") << bad;
}
