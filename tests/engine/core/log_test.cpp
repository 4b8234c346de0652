#include <engine/core/log.hpp>

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace engine::core;

TEST(Log, LevelsFilterAndSinkCaptures) {
  std::vector<std::pair<LogLevel, std::string>> seen;
  log_set_sink([&](LogLevel l, std::string_view m) { seen.emplace_back(l, std::string(m)); });
  auto old = log_level();
  log_set_level(LogLevel::warn);
  log_info("hidden {}", 1);
  log_warn("shown {}", 2);
  log_error("also {}", "shown");
  log_set_level(old);
  log_set_sink({});
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0].first, LogLevel::warn);
  EXPECT_EQ(seen[0].second, "shown 2");
  EXPECT_EQ(seen[1].second, "also shown");
}

TEST(Log, ParseNames) {
  EXPECT_EQ(log_level_parse("debug"), LogLevel::debug);
  EXPECT_EQ(log_level_parse("off"), LogLevel::off);
  EXPECT_FALSE(log_level_parse("loud").has_value());
}
