#include <engine/core/result.hpp>

#include <gtest/gtest.h>

#include <type_traits>

#include <memory>
#include <string>

using namespace engine::core;

namespace {
Result<int> parse_positive(int v) {
  if (v <= 0) return fail(ErrorCode::invalid_argument, "value {} is not positive", v);
  return v;
}
Status chain(int v) {
  ENGINE_TRY_STATUS(parse_positive(v));
  return {};
}
// The doubled value of a parsed number, through ENGINE_TRY.
Result<int> doubled(int v) {
  ENGINE_TRY(value, parse_positive(v));
  static_assert(std::is_same_v<decltype(value), int&>);
  return value * 2;
}
}  // namespace

TEST(Result, TryGivesTheValueOrReturnsTheError) {
  auto ok = doubled(21);
  ASSERT_TRUE(ok);
  EXPECT_EQ(*ok, 42);
  auto bad = doubled(-3);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, parse_positive(-3).error().message);
  EXPECT_EQ(bad.error().code, parse_positive(-3).error().code);
}

TEST(Result, HoldsValue) {
  auto r = parse_positive(4);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(*r, 4);
  EXPECT_EQ(r.value_or(7), 4);
}

TEST(Result, HoldsErrorWithCodeAndMessage) {
  auto r = parse_positive(-2);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(r.error().message, "value -2 is not positive");
  EXPECT_EQ(r.error().to_string(), "invalid_argument: value -2 is not positive");
  EXPECT_EQ(r.value_or(7), 7);
}

TEST(Result, ValueOnErrorThrowsFatal) {
  auto r = parse_positive(0);
  EXPECT_THROW((void)r.value(), FatalError);
}

TEST(Result, MoveOnlyPayload) {
  Result<std::unique_ptr<int>> r(std::make_unique<int>(3));
  ASSERT_TRUE(r);
  std::unique_ptr<int> p = std::move(r).value();
  EXPECT_EQ(*p, 3);
}

TEST(Result, StatusPropagatesThroughTry) {
  EXPECT_TRUE(chain(1).has_value());
  auto s = chain(-1);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::invalid_argument);
}

TEST(Assert, ThrowsFatalWithMessage) {
  try {
    ENGINE_ASSERT(1 + 1 == 3, "arithmetic broke");
    FAIL() << "no throw";
  } catch (const FatalError& e) {
    EXPECT_NE(std::string(e.what()).find("arithmetic broke"), std::string::npos);
  }
}
