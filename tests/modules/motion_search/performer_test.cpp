// The engine module follows performers: a window spanning two performers (another source, another
// user id, time restarting) is cut at the switch with no failed query and no warning; a window on
// an ended source is skipped quietly; each performer's body size is measured over the frames seen
// of them (bounded) and used by their queries.

#include <motion_search/module.hpp>

#include <engine/assets/body_stream_io.hpp>
#include <engine/core/log.hpp>

#include "test_support.hpp"

#include "embedded_library.hpp"

#include <gtest/gtest.h>

#include <glm/gtc/quaternion.hpp>

using namespace motion_search;
using namespace engine;

namespace {
using test_fixture::library;
using test_fixture::stream;
std::shared_ptr<const MotionIndex> embedded_index() { return test_fixture::embedded_index(16); }

// Collects warnings and errors logged while alive.
struct LogCapture {
  std::vector<std::string> loud;
  LogCapture() {
    core::log_set_sink([this](core::LogLevel l, std::string_view m) {
      if (l >= core::LogLevel::warn) loud.emplace_back(m);
    });
  }
  ~LogCapture() { core::log_set_sink({}); }
};

// Plays one stream, then from `switch_at` another whose times restart from 0 (a source that
// restarts its clock, as a replayed file or a re-initialised sensor does).
class RestartingSource final : public input::BodySource {
 public:
  RestartingSource(anim::BodyStream a, anim::BodyStream b, double switch_at)
      : a_(std::move(a), true), b_(std::move(b)), switch_at_(switch_at) {}
  core::Result<std::size_t> poll(double now, std::vector<anim::BodyFrame>& out) override {
    if (now < switch_at_) return a_.poll(now, out);
    std::size_t n = 0;
    while (next_ < b_.frames.size() && b_.frames[next_].time_s - b_.frames.front().time_s <= now - switch_at_) {
      auto f = b_.frames[next_++];
      f.time_s -= b_.frames.front().time_s;  // time restarts at 0
      out.push_back(f);
      ++n;
    }
    return n;
  }
  bool connected() const override { return true; }
  std::string describe() const override { return "restarting"; }

 private:
  input::RecordedSource a_;
  anim::BodyStream b_;
  double switch_at_;
  std::size_t next_ = 0;
};

struct World {
  ecs::Registry reg;
  ecs::Schedule schedule;
  std::vector<RetrievalEvent> events;
  core::FrameClock clock = core::FrameClock::fixed_step(1.0 / 30.0);
  core::FrameTime now{};
  explicit World(ModuleConfig config = ModuleConfig{embedded_index(), {}}) {
    EXPECT_TRUE(install(reg, schedule, std::move(config)));
    EXPECT_TRUE(schedule.add_system("animation", "collect", [this](ecs::Registry& r, const core::FrameTime&) {
      r.events<RetrievalEvent>().drain([this](RetrievalEvent& e) { events.push_back(e); });
    }));
  }
  void run(double seconds) {
    for (int f = 0; f < int(std::lround(seconds * 30.0)); ++f) schedule.run(reg, now = clock.tick());
  }
  ecs::Entity performer(std::unique_ptr<input::BodySource> src, Trigger trigger = Trigger::timer) {
    auto e = reg.create();
    BodyInput in;
    in.source = std::move(src);
    reg.emplace<BodyInput>(e, std::move(in));
    CaptureWindow cw;
    cw.trigger = trigger;
    reg.emplace<CaptureWindow>(e, std::move(cw));
    return e;
  }
  const MotionSearchContext& ctx() { return reg.ctx().get<MotionSearchContext>(); }
};

void expect_no_failures(const World& w, const LogCapture& log) {
  for (const auto& ev : w.events) EXPECT_FALSE(ev.error) << ev.error->message;
  for (const auto& m : log.loud) ADD_FAILURE() << "logged: " << m;
}
}  // namespace

TEST(Performer, WindowSpanningASourceSwitchIsCutWithNoFailedQueryAndNoWarning) {
  LogCapture log;
  World w;
  auto e = w.performer(std::make_unique<input::RecordedSource>(stream("kick"), true));
  w.run(1.0);  // halfway through the first window
  auto& in = w.reg.get<BodyInput>(e);
  in.source = std::make_unique<input::RecordedSource>(stream("bow"), true, "bow", w.now.time_s);
  w.run(6.5);
  expect_no_failures(w, log);
  ASSERT_GE(w.events.size(), 2u);
  EXPECT_EQ(w.ctx().performers, 2u);
  // the first window closes a full T after the switch, holding only the second performer
  EXPECT_NEAR(w.events[0].time_s, 1.0 + embedded_index()->settings.window_s, 2.0 / 30.0);
  int bows = 0;
  for (const auto& ev : w.events) {
    EXPECT_EQ(ev.performer_id, 2u);
    bows += !ev.labels.empty() && ev.labels[0] == "bow";
  }
  EXPECT_GE(bows, int(w.events.size()) - 1);
}

TEST(Performer, UserIdChangeAndTimeRestartAlsoStartANewPerformer) {
  {
    LogCapture log;
    World w;
    auto e = w.performer(std::make_unique<input::RecordedSource>(stream("wave"), true));
    w.run(1.2);
    w.reg.get<BodyInput>(e).user = 7;  // the sensor reports another user
    w.run(3.0);
    expect_no_failures(w, log);
    ASSERT_FALSE(w.events.empty());
    EXPECT_EQ(w.ctx().performers, 2u);
    EXPECT_EQ(w.events[0].performer_id, 2u);
  }
  {
    LogCapture log;
    World w;
    w.performer(std::make_unique<RestartingSource>(stream("kick"), stream("punch"), 1.0));
    w.run(5.5);
    expect_no_failures(w, log);
    ASSERT_FALSE(w.events.empty());
    EXPECT_EQ(w.ctx().performers, 2u);
    for (const auto& ev : w.events) EXPECT_EQ(ev.performer_id, 2u);
  }
}

TEST(Performer, AWindowOnAnEndedSourceIsSkippedQuietly) {
  LogCapture log;
  World w;
  auto s = stream("jump");
  const double dur = s.duration_s();
  w.performer(std::make_unique<input::RecordedSource>(std::move(s), false));
  w.run(dur + 6.0);  // windows keep starting after the last frame
  expect_no_failures(w, log);
  EXPECT_GE(w.events.size(), 2u);
  EXPECT_GE(w.ctx().skipped, 1u);
}

TEST(Performer, OnePerformerMeasuredOverAllSeenAndANewOneAfresh) {
  World w;
  auto e = w.performer(std::make_unique<input::RecordedSource>(stream("walk"), true));
  w.run(6.2);
  ASSERT_GE(w.events.size(), 3u);
  // one performer: the size comes from all frames seen so far, more with every window
  for (std::size_t k = 0; k < w.events.size(); ++k) {
    ASSERT_TRUE(w.events[k].body_scale);
    EXPECT_EQ(w.events[k].performer_id, 1u);
    if (k > 0) {
      EXPECT_GT(w.events[k].body_scale->frames_used, w.events[k - 1].body_scale->frames_used);
    }
  }
  const auto& track = w.reg.get<PerformerTrack>(e);
  EXPECT_LE(track.performer.frames.size(), PerformerScale::capacity);
  // another source after a pause: a new performer, measured afresh
  auto& src = w.reg.get<BodyInput>(e);
  auto stopped = std::move(src.source);
  src.source = std::make_unique<input::RecordedSource>(stream("walk"), true, "walk again", w.now.time_s + 2.0);
  std::size_t before = w.events.size();
  w.run(5.0);
  ASSERT_GT(w.events.size(), before);
  EXPECT_GT(w.events.back().performer_id, 1u);
  // the window open at the switch closes with the first performer's frames alone; then the second's
  std::size_t second = before;
  while (second < w.events.size() && w.events[second].performer_id == 1u) ++second;
  ASSERT_LT(second, w.events.size());
  EXPECT_EQ(w.events[second].performer_id, 2u);
  ASSERT_TRUE(w.events[second].body_scale);
  EXPECT_LT(w.events[second].body_scale->frames_used, w.events[second - 1].body_scale->frames_used);
  EXPECT_LE(w.events[second].body_scale->frames_used, 62u);
}

TEST(Performer, ScaleMemoryIsBoundedAndSpreadOverTheWholePerformance) {
  auto s = stream("walk");
  PerformerScale p;
  p.reset(1);
  std::size_t offered = 0;
  for (int loop = 0; loop < 8; ++loop)
    for (auto f : s.frames) {
      f.time_s += loop * (s.duration_s() + 1.0 / 30.0);
      p.add(f);
      ++offered;
    }
  EXPECT_LE(p.frames.size(), PerformerScale::capacity);
  EXPECT_GE(p.frames.size(), PerformerScale::capacity / 2);
  EXPECT_GT(p.stride, 1u);
  // kept frames reach back to the start and forward to the end
  EXPECT_LT(p.frames.front().time_s, s.duration_s() * 0.1);
  EXPECT_GT(p.frames.back().time_s, 7.0 * s.duration_s());
  auto whole = body_scale_estimate(s.frames).value();
  const BodyScale* est = p.current();
  ASSERT_NE(est, nullptr);
  EXPECT_NEAR(est->height, whole.height, 0.02 * whole.height);
  p.reset(2);
  EXPECT_EQ(p.current(), nullptr);
}

TEST(Performer, QueriesUseThePerformersScaleAndMatchTheLibrary) {
  World w;
  auto e = w.performer(std::make_unique<input::RecordedSource>(stream("punch"), true), Trigger::request);
  w.run(2.5);  // frames seen before the capture count towards the size
  w.reg.get<CaptureWindow>(e).start_requested = true;
  w.reg.get<CaptureWindow>(e).record_to = "unused";  // keeps a copy of the window's frames
  w.run(2.2);
  ASSERT_EQ(w.events.size(), 1u);
  const auto& ev = w.events[0];
  ASSERT_FALSE(ev.error);
  ASSERT_TRUE(ev.body_scale);
  EXPECT_GT(ev.body_scale->frames_used, 70u);  // more than the window's 60 frames
  // replaying the recorded window with that size reproduces the event's ranking
  const auto& cw = w.reg.get<CaptureWindow>(e);
  std::vector<anim::BodyFrame> upto_close;
  for (const auto& f : cw.recorded)
    if (f.time_s <= ev.time_s + 1e-9) upto_close.push_back(f);
  QueryOptions o;
  o.body_scale = &*ev.body_scale;
  auto r = index_query(*embedded_index(), upto_close, -1.0, o);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_NEAR(r->usable.height_m, ev.result.usable.height_m, 1e-9);
  ASSERT_EQ(r->ranking.size(), ev.result.ranking.size());
  for (std::size_t k = 0; k < r->ranking.size(); ++k) {
    EXPECT_EQ(r->ranking[k].clip, ev.result.ranking[k].clip);
    EXPECT_EQ(r->ranking[k].score, ev.result.ranking[k].score);
  }
}

TEST(Performer, ASensorTiltedDownIsLevelledFromThePerformersUprightFramesAndFindsTheAction) {
  // the held-out performer's kick seen by a sensor on a shelf: 20 degrees down about its x axis
  auto tilted = stream("kick");
  const glm::mat3 r = glm::mat3_cast(glm::angleAxis(-20.0f * 3.14159265f / 180.0f, glm::vec3(1, 0, 0)));  // up leans towards it
  for (auto& f : tilted.frames)
    for (auto& p : f.positions) p = r * p;
  World w;
  auto e = w.performer(std::make_unique<input::RecordedSource>(tilted, true), Trigger::request);
  w.run(2.5);
  w.reg.get<CaptureWindow>(e).start_requested = true;
  w.reg.get<CaptureWindow>(e).record_to = "unused";
  w.run(2.2);
  ASSERT_EQ(w.events.size(), 1u);
  const auto& ev = w.events[0];
  ASSERT_FALSE(ev.error) << ev.error->message;
  ASSERT_TRUE(ev.sensor_level);
  EXPECT_NEAR(ev.sensor_level->tilt_deg, 20.0, 5.0);
  EXPECT_TRUE(ev.result.usable.levelled);
  // measured over every upright frame seen of the performer, not the window's alone
  const auto& cw = w.reg.get<CaptureWindow>(e);
  auto own = sensor_level_estimate(cw.recorded);
  EXPECT_GT(ev.sensor_level->frames_used, own ? own->frames_used : 0u);
  ASSERT_FALSE(ev.labels.empty());
  EXPECT_EQ(ev.labels[0], "kick");
}

TEST(Performer, AStreamWithAGapOfSecondsCutsTheWindowAndLosesNothingAfter) {
  // the sensor delivers nothing for 4 s in the middle of a capture (the person walked out of view,
  // a USB hiccup): the window open across the gap is cut there, the engine runs on, and the frames
  // after the gap fill the following windows, which still find the action
  LogCapture log;
  World w;
  auto s = stream("kick");
  anim::BodyStream looped;
  for (int loop = 0; loop < 4; ++loop)
    for (auto f : s.frames) {
      f.time_s += loop * (s.duration_s() + 1.0 / 30.0);
      looped.frames.push_back(f);
    }
  const double gap_from = 1.0, gap_to = 5.0;
  std::erase_if(looped.frames, [&](const anim::BodyFrame& f) { return f.time_s >= gap_from && f.time_s < gap_to; });
  const double end = looped.frames.back().time_s;
  w.performer(std::make_unique<input::RecordedSource>(std::move(looped), false), Trigger::sliding);
  w.run(end + 0.5);
  expect_no_failures(w, log);
  EXPECT_EQ(w.ctx().performers, 2u);  // the gap started a new performer: the window was cut
  ASSERT_GE(w.events.size(), 3u);
  int kicks = 0, after = 0;
  for (const auto& ev : w.events) {
    // no window holds frames from both sides of the gap
    EXPECT_TRUE(ev.result.window_start_s >= gap_to - 1e-9 || ev.result.window_start_s + ev.result.window_length_s <= gap_from + 1e-9)
        << ev.result.window_start_s << " + " << ev.result.window_length_s;
    if (ev.result.window_start_s >= gap_to - 1e-9) {
      ++after;
      kicks += !ev.labels.empty() && ev.labels[0] == "kick";
    }
  }
  EXPECT_GE(after, 3);
  EXPECT_GE(kicks, after - 1);
}
