#include <engine/core/result.hpp>

#include <gtest/gtest.h>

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
}  // namespace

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
