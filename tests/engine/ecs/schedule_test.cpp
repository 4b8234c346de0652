#include <engine/ecs/registry.hpp>
#include <engine/ecs/schedule.hpp>

#include <gtest/gtest.h>

using namespace engine::ecs;
using engine::core::FrameTime;

TEST(Schedule, DefaultPhasesInOrder) {
  Schedule s;
  // the engine's generic phases only: a module adds its own (motion_search: capture, search)
  EXPECT_EQ(s.phases(), (std::vector<std::string>{"input", "update", "animation", "render"}));
}

TEST(Schedule, RunsPhasesThenInsertionOrder) {
  Registry r;
  Schedule s;
  std::vector<std::string> trace;
  auto sys = [&](std::string name) { return [&trace, name](Registry&, const FrameTime&) { trace.push_back(name); }; };
  ASSERT_TRUE(s.add_system("render", "draw", sys("draw")));
  ASSERT_TRUE(s.add_system("input", "poll", sys("poll")));
  ASSERT_TRUE(s.add_system("animation", "blend", sys("blend")));
  ASSERT_TRUE(s.add_system("input", "poll2", sys("poll2")));
  s.run(r, FrameTime{});
  EXPECT_EQ(trace, (std::vector<std::string>{"poll", "poll2", "blend", "draw"}));
  EXPECT_EQ(s.order().front(), "input/poll");
  EXPECT_EQ(s.last_timings().size(), 4u);
}

TEST(Schedule, ErrorsOnUnknownPhaseAndDuplicateName) {
  Schedule s;
  auto noop = [](Registry&, const FrameTime&) {};
  auto bad = s.add_system("physics", "x", noop);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("physics"), std::string::npos);
  ASSERT_TRUE(s.add_system("input", "x", noop));
  EXPECT_FALSE(s.add_system("render", "x", noop));
  EXPECT_TRUE(s.remove_system("x"));
  EXPECT_FALSE(s.remove_system("x"));
}

TEST(Schedule, CustomPhaseInsertion) {
  Schedule s;
  ASSERT_TRUE(s.add_phase("physics", "animation"));
  EXPECT_EQ(s.phases()[3], "physics");
  EXPECT_FALSE(s.add_phase("physics", "input"));
  EXPECT_FALSE(s.add_phase("late", "nope"));
  ASSERT_TRUE(s.add_phase("first", ""));
  EXPECT_EQ(s.phases()[0], "first");
}

TEST(Schedule, SystemsSeeFrameTimeAndWorld) {
  Registry r;
  Schedule s;
  r.ctx().emplace<double>(0.0);
  ASSERT_TRUE(s.add_system("input", "acc", [](Registry& w, const FrameTime& t) { w.ctx().get<double>() += t.dt_s; }));
  auto clock = engine::core::FrameClock::fixed_step(0.25);
  for (int i = 0; i < 4; ++i) s.run(r, clock.tick());
  EXPECT_DOUBLE_EQ(r.ctx().get<double>(), 1.0);
}

TEST(Schedule, EnsurePhaseIsIdempotentAndChecksOrder) {
  Schedule s;
  ASSERT_TRUE(s.ensure_phase("capture", "input"));
  ASSERT_TRUE(s.ensure_phase("search", "capture"));
  ASSERT_TRUE(s.ensure_phase("capture", "input"));  // a second install: nothing changes
  EXPECT_EQ(s.phases(), (std::vector<std::string>{"input", "capture", "search", "update", "animation", "render"}));
  EXPECT_TRUE(s.has_phase("search"));
  EXPECT_FALSE(s.has_phase("physics"));
  auto wrong = s.ensure_phase("input", "render");  // exists, but before the phase it must follow
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().message.find("input"), std::string::npos);
  EXPECT_FALSE(s.ensure_phase("late", "nope"));
  ASSERT_TRUE(s.add_system("search", "q", [](Registry&, const FrameTime&) {}));
  EXPECT_TRUE(s.has_system("q"));
  EXPECT_FALSE(s.has_system("r"));
}
