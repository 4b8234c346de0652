#include <engine/core/time.hpp>

#include <gtest/gtest.h>

using namespace engine::core;

TEST(FrameClock, FixedStepAdvancesExactly) {
  auto clock = FrameClock::fixed_step(0.5);
  auto t0 = clock.tick();
  EXPECT_EQ(t0.frame, 0u);
  EXPECT_DOUBLE_EQ(t0.time_s, 0.0);
  auto t1 = clock.tick();
  auto t2 = clock.tick();
  EXPECT_EQ(t2.frame, 2u);
  EXPECT_DOUBLE_EQ(t1.dt_s, 0.5);
  EXPECT_DOUBLE_EQ(t2.time_s, 1.0);
}

TEST(FrameClock, RealTimeIsMonotonicAndClamped) {
  auto clock = FrameClock::real_time(0.1);
  auto t0 = clock.tick();
  EXPECT_DOUBLE_EQ(t0.dt_s, 0.0);
  auto t1 = clock.tick();
  EXPECT_GE(t1.time_s, t0.time_s);
  EXPECT_LE(t1.dt_s, 0.1);
  EXPECT_EQ(t1.frame, 1u);
}
