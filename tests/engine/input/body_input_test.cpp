// Body polling in the ECS (engine/input/body_input.hpp): BodyInput polled in the input phase,
// a lost source, playlists played in turn.

#include <engine/input/body_input.hpp>

#include <gtest/gtest.h>

using namespace engine;

namespace {

// 30 Hz frames of a body standing still, for `seconds`
anim::BodyStream still_stream(double seconds, float x = 0.0f) {
  anim::BodyStream s;
  for (int k = 0; k <= int(seconds * 30.0); ++k) {
    anim::BodyFrame f;
    f.time_s = 10.0 + k / 30.0;  // a stream's own clock need not start at 0
    for (std::size_t j = 0; j < anim::kBodyJoints; ++j) f.positions[j] = glm::vec3(x, 1.0f + 0.05f * float(j), 2.5f), f.confidence[j] = 1.0f;
    s.frames.push_back(f);
  }
  return s;
}

class CountingSource final : public input::BodySource {
 public:
  explicit CountingSource(int fail_after) : fail_after_(fail_after) {}
  core::Result<std::size_t> poll(double now_s, std::vector<anim::BodyFrame>& out) override {
    if (++polls > fail_after_) return core::fail(core::ErrorCode::device_error, "cable pulled");
    anim::BodyFrame f;
    f.time_s = now_s;
    out.push_back(f);
    return std::size_t(1);
  }
  bool connected() const override { return true; }
  std::string describe() const override { return "counting"; }
  int polls = 0;

 private:
  int fail_after_;
};

}  // namespace

TEST(BodyInput, PolledEveryFrameIntoRecentAndLostOnceOnFailure) {
  ecs::Registry reg;
  ecs::Schedule schedule;
  ASSERT_TRUE(input::install(reg, schedule));
  ASSERT_TRUE(input::install(reg, schedule));  // a second install adds nothing
  EXPECT_EQ(schedule.order(), (std::vector<std::string>{"input/input.poll_bodies"}));
  auto e = reg.create();
  auto source = std::make_unique<CountingSource>(3);
  CountingSource* counting = source.get();
  reg.emplace<input::BodyInput>(e).source = std::move(source);
  auto clock = core::FrameClock::fixed_step(1.0 / 30.0);
  for (int f = 0; f < 3; ++f) {
    const auto t = clock.tick();
    schedule.run(reg, t);
    ASSERT_EQ(reg.get<input::BodyInput>(e).recent.size(), 1u);  // this frame's only, not accumulated
    EXPECT_DOUBLE_EQ(reg.get<input::BodyInput>(e).recent[0].time_s, t.time_s);
  }
  EXPECT_FALSE(reg.get<input::BodyInput>(e).lost);
  for (int f = 0; f < 3; ++f) schedule.run(reg, clock.tick());
  const auto& in = reg.get<input::BodyInput>(e);
  EXPECT_TRUE(in.lost);
  EXPECT_EQ(in.lost_reason, "cable pulled");
  EXPECT_TRUE(in.recent.empty());
  EXPECT_EQ(counting->polls, 4);  // a lost source is not polled again
}

TEST(BodyInput, InstallNeedsAnInputPhase) {
  ecs::Registry reg;
  ecs::Schedule schedule(std::vector<std::string>{"update"});
  EXPECT_FALSE(input::install(reg, schedule));
}

TEST(BodyPlaylist, EntriesPlayInTurnEachFromItsOwnStart) {
  ecs::Registry reg;
  ecs::Schedule schedule;
  ASSERT_TRUE(input::install(reg, schedule));
  ASSERT_TRUE(schedule.add_system("update", "playlist", input::update_body_playlists));
  auto e = reg.create();
  input::BodyPlaylist list;
  list.entries.push_back({"first", still_stream(1.0, 0.0f), nullptr});
  list.entries.push_back({"second", still_stream(0.5, 1.0f), nullptr});
  reg.emplace<input::BodyPlaylist>(e, std::move(list));
  ASSERT_TRUE(input::body_playlist_start(reg, e, 0.0));
  auto clock = core::FrameClock::fixed_step(1.0 / 30.0);
  std::vector<std::string> seen;
  double second_started = -1;
  for (int f = 0; f < 90; ++f) {
    schedule.run(reg, clock.tick());
    const auto& in = reg.get<input::BodyInput>(e);
    for (const auto& fr : in.recent) {
      const std::string who = fr.positions[0].x == 0.0f ? "first" : "second";
      if (seen.empty() || seen.back() != who) seen.push_back(who);
      if (who == "second" && second_started < 0) second_started = fr.time_s;
    }
  }
  EXPECT_EQ(seen, (std::vector<std::string>{"first", "second"}));
  const auto& done = reg.get<input::BodyPlaylist>(e);
  EXPECT_TRUE(done.done());
  // the second entry started on the frame that polled the first one's last frame (due 1 s after
  // its start at 0), on the frame clock
  EXPECT_NEAR(done.started_s, 1.0, 1e-9);
  EXPECT_NEAR(second_started, done.started_s, 1e-9);
  EXPECT_FALSE(input::body_playlist_start(reg, e, 5.0));
}
