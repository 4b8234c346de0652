#include <motion_search/module.hpp>

#include <engine/assets/body_stream_io.hpp>

#include "test_support.hpp"

#include "embedded_library.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

#include <cmath>

using namespace motion_search;
using namespace engine;

namespace {
using test_fixture::library;
using test_fixture::stream;
std::shared_ptr<const MotionIndex> embedded_index() { return test_fixture::embedded_index(24); }

// A sensor that goes away after `lifetime_s`.
class FlakySource final : public input::BodySource {
 public:
  FlakySource(anim::BodyStream s, double lifetime) : player_(std::move(s), true), lifetime_(lifetime) {}
  core::Result<std::size_t> poll(double now, std::vector<anim::BodyFrame>& out) override {
    if (now > lifetime_) {
      gone_ = true;
      return core::fail(core::ErrorCode::device_error, "USB cable pulled");
    }
    return player_.poll(now, out);
  }
  bool connected() const override { return !gone_; }
  std::string describe() const override { return "flaky"; }

 private:
  input::RecordedSource player_;
  double lifetime_;
  bool gone_ = false;
};

struct World {
  ecs::Registry reg;
  ecs::Schedule schedule;
  std::vector<RetrievalEvent> events;
  World() {
    EXPECT_TRUE(install(reg, schedule, ModuleConfig{embedded_index(), {}}));
    EXPECT_TRUE(schedule.add_system("animation", "collect", [this](ecs::Registry& r, const core::FrameTime&) {
      r.events<RetrievalEvent>().drain([this](RetrievalEvent& e) { events.push_back(e); });
    }));
  }
  core::FrameClock clock = core::FrameClock::fixed_step(1.0 / 30.0);
  void run(double seconds) {
    for (int f = 0; f < int(std::lround(seconds * 30.0)); ++f) schedule.run(reg, clock.tick());
  }
};
}  // namespace

TEST(RecordedSource, RealTimeDeliveryAndLooping) {
  auto s = stream("walk");
  const double dur = s.duration_s();
  input::RecordedSource src(s, true);
  std::vector<anim::BodyFrame> out;
  ASSERT_TRUE(src.poll(0.0, out));
  EXPECT_EQ(out.size(), 1u);  // only the first frame is due at t = 0
  out.clear();
  ASSERT_TRUE(src.poll(1.0, out));
  EXPECT_NEAR(double(out.size()), 30.0, 1.0);
  out.clear();
  ASSERT_TRUE(src.poll(dur * 2.5, out));  // looped twice more
  for (std::size_t i = 1; i < out.size(); ++i) ASSERT_GT(out[i].time_s, out[i - 1].time_s);
  EXPECT_GT(out.back().time_s, dur * 2.0);
  input::RecordedSource once(s, false);
  out.clear();
  ASSERT_TRUE(once.poll(1e6, out));
  EXPECT_EQ(out.size(), s.frames.size());
  EXPECT_TRUE(once.finished());
}

TEST(Module, InstallRegistersThreeSystemsInPhases) {
  World w;
  auto order = w.schedule.order();
  ASSERT_GE(order.size(), 5u);
  // body polling is the engine's (engine::input), the module's phases come right after "input"
  EXPECT_EQ(order[0], "input/input.poll_bodies");
  EXPECT_EQ(order[1], "capture/motion_search.performers");
  EXPECT_EQ(order[2], "capture/motion_search.capture");
  EXPECT_EQ(order[3], "search/motion_search.search");
  EXPECT_EQ(w.schedule.phases(), (std::vector<std::string>{"input", "capture", "search", "update", "animation", "render"}));
  ecs::Schedule no_phases(std::vector<std::string>{"update"});
  ecs::Registry r2;
  EXPECT_FALSE(install(r2, no_phases, ModuleConfig{embedded_index(), {}}));
}

TEST(Module, TimerWindowQueriesOnTheFrameItClosesAndFindsTheAction) {
  World w;
  auto e = w.reg.create();
  w.reg.emplace<BodyInput>(e, BodyInput{std::make_unique<input::RecordedSource>(stream("kick"), true), {}, false, {}});
  CaptureWindow cw;
  cw.trigger = Trigger::timer;
  w.reg.emplace<CaptureWindow>(e, std::move(cw));
  w.run(4.5);
  ASSERT_GE(w.events.size(), 2u);
  const double T = embedded_index()->settings.window_s;
  EXPECT_NEAR(w.events[0].time_s, T, 1.0 / 30.0 + 1e-9);
  int kicks = 0;
  for (const auto& ev : w.events) {
    ASSERT_FALSE(ev.error) << ev.error->message;
    ASSERT_FALSE(ev.labels.empty());
    kicks += ev.labels[0] == "kick";
  }
  EXPECT_GE(kicks, int(w.events.size()) - 1);
  // the query time is recorded (its size is a benchmark's business, not a test's: bench/bench_motion_search)
  const double us = w.reg.ctx().get<MotionSearchContext>().last_query_us;
  EXPECT_TRUE(std::isfinite(us));
  EXPECT_GT(us, 0.0);
}

TEST(Module, RequestTriggerAndHeldKeyLowConfidenceIsRecorded) {
  World w;
  auto e = w.reg.create();
  w.reg.emplace<BodyInput>(e, BodyInput{std::make_unique<input::RecordedSource>(stream("wave"), true), {}, false, {}});
  CaptureWindow cw;
  cw.trigger = Trigger::request;
  cw.record_to = test::temp_dir() / "session.csv";
  w.reg.emplace<CaptureWindow>(e, std::move(cw));
  w.run(0.5);
  EXPECT_TRUE(w.events.empty());  // nothing until the key is pressed
  auto& win = w.reg.get<CaptureWindow>(e);
  win.start_requested = true;
  win.low_confidence_held = true;
  w.run(1.0);
  w.reg.get<CaptureWindow>(e).low_confidence_held = false;
  w.run(1.5);
  ASSERT_EQ(w.events.size(), 1u);
  const auto& rec = w.reg.get<CaptureWindow>(e).recorded;
  ASSERT_FALSE(rec.empty());
  int held = 0;
  for (const auto& f : rec) held += f.weight == 0.0f;
  EXPECT_NEAR(double(held), 30.0, 2.0);  // the second of holding the key
  ASSERT_TRUE(capture_save_recording(w.reg.get<CaptureWindow>(e), *w.reg.get<CaptureWindow>(e).record_to));
  auto back = assets::body_stream_load(*w.reg.get<CaptureWindow>(e).record_to);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->frames.size(), rec.size());
}

TEST(Module, SensorLostMidCaptureEndsItCleanlyAndTheEngineRuns) {
  World w;
  auto e = w.reg.create();
  w.reg.emplace<BodyInput>(e, BodyInput{std::make_unique<FlakySource>(stream("walk"), 1.0), {}, false, {}});
  CaptureWindow cw;
  cw.trigger = Trigger::timer;
  w.reg.emplace<CaptureWindow>(e, std::move(cw));
  w.run(3.0);  // keeps running after the loss
  ASSERT_EQ(w.events.size(), 1u);
  ASSERT_TRUE(w.events[0].error.has_value());
  EXPECT_NE(w.events[0].error->message.find("capture ended"), std::string::npos);
  EXPECT_TRUE(w.reg.get<BodyInput>(e).lost);
}

TEST(Module, SlidingWindowQueriesEverySlide) {
  World w;
  auto e = w.reg.create();
  w.reg.emplace<BodyInput>(e, BodyInput{std::make_unique<input::RecordedSource>(stream("jumping_jacks"), true), {}, false, {}});
  CaptureWindow cw;
  cw.trigger = Trigger::sliding;
  cw.slide_s = 0.5;
  w.reg.emplace<CaptureWindow>(e, std::move(cw));
  w.run(4.0);
  EXPECT_GE(w.events.size(), 5u);
  EXPECT_EQ(w.events.back().labels.at(0), "jumping_jacks");
}

// The demo's cached index: built on first use, loaded after, and rebuilt (not used) once the
// library's clips change, as a user adding a clip to the folder expects.
TEST(MotionSearchModule, CachedIndexIsRebuiltWhenTheLibraryChanges) {
  const auto dir = engine::test::temp_dir();
  const auto clips = dir / "clips";
  std::filesystem::create_directories(clips);
  for (const char* name : {"p1_walk.bvh", "p1_kick.bvh"}) std::filesystem::copy_file(library() / "clips" / name, clips / name);
  const auto cache = dir / "cache.idx";
  bool built = false;
  auto first = index_load_or_build(cache, clips, &built);
  ASSERT_TRUE(first) << first.error().message;
  EXPECT_TRUE(built);
  EXPECT_EQ(first->clips.size(), 2u);
  auto again = index_load_or_build(cache, clips, &built);
  ASSERT_TRUE(again);
  EXPECT_FALSE(built) << "the same clips: the cache is used";
  std::filesystem::copy_file(library() / "clips" / "p2_wave.bvh", clips / "p2_wave.bvh");
  auto grown = index_load_or_build(cache, clips, &built);
  ASSERT_TRUE(grown);
  EXPECT_TRUE(built) << "a clip added: rebuilt";
  EXPECT_EQ(grown->clips.size(), 3u);
  // a clip replaced by another of the same name
  std::filesystem::copy_file(library() / "clips" / "p2_kick.bvh", clips / "p1_kick.bvh", std::filesystem::copy_options::overwrite_existing);
  auto changed = index_load_or_build(cache, clips, &built);
  ASSERT_TRUE(changed);
  EXPECT_TRUE(built) << "a clip changed: rebuilt";
  // found by a sweep (2026-12-25): built once without the sensor models (a partial assets
  // folder), the cache was used after they came back; other sensor models rebuild it
  const auto assets = dir / "assets";
  std::filesystem::create_directories(assets);
  const char* before = std::getenv("ENGINE_ASSETS_DIR");
  const std::string restore = before ? before : "";
  ::setenv("ENGINE_ASSETS_DIR", assets.c_str(), 1);
  std::string warning;
  auto bare = index_load_or_build(cache, clips, &built, &warning);
  if (before) ::setenv("ENGINE_ASSETS_DIR", restore.c_str(), 1);
  else ::unsetenv("ENGINE_ASSETS_DIR");
  ASSERT_TRUE(bare) << bare.error().message;
  EXPECT_TRUE(built) << "no sensor models: rebuilt";
  EXPECT_NE(warning.find("no sensor models folder"), std::string::npos) << warning;
  auto whole = index_load_or_build(cache, clips, &built);
  ASSERT_TRUE(whole);
  EXPECT_TRUE(built) << "the sensor models back: rebuilt";
  EXPECT_GT(whole->samples.rows(), bare->samples.rows());
  ASSERT_TRUE(index_load_or_build(cache, clips, &built));
  EXPECT_FALSE(built) << "the same again: the cache is used";
}
