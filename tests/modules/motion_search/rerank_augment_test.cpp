// Time-weighted re-ranking, on-the-spot copies, and the cross-sensor and stand-in protocols.

#include <motion_search/augment.hpp>
#include <motion_search/eval.hpp>
#include <motion_search/eval_real.hpp>
#include <motion_search/motion_index.hpp>
#include <motion_search/rerank.hpp>

#include <engine/anim/body_map.hpp>
#include <engine/anim/kinect_sim.hpp>
#include <engine/assets/body_stream_io.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

using namespace motion_search;
using namespace engine;
using J = anim::BodyJoint;

namespace {
std::filesystem::path library() { return test::source_dir() / "assets" / "motion"; }

const std::vector<ClipSource>& embedded() {
  static auto sources = load_clip_sources({library() / "clips"}, {}).value();
  return sources;
}

const MotionIndex& embedded_index() {
  static MotionIndex index = [] {
    IndexSettings st;
    st.forest.trees = 32;
    return index_build(embedded(), st).value();
  }();
  return index;
}

anim::BodyStream stream_of(const ClipSource& s) {
  auto clip = anim::clip_resample(s.clip, 30.0);
  return anim::clip_to_body_stream(clip, anim::body_map_auto(clip.skeleton).value());
}

const ClipSource& source_named(const std::string& stem) {
  for (const auto& s : embedded())
    if (std::filesystem::path(s.path).stem() == stem) return s;
  ADD_FAILURE() << "no clip " << stem;
  return embedded().front();
}

float dist(glm::vec3 a, glm::vec3 b) { return glm::length(a - b); }
}  // namespace

TEST(Rerank, DatabaseWindowsAreWeightedLikeTheQuery) {
  const auto& idx = embedded_index();
  // the database's own clip as the query, its middle marked untrusted: the re-ranked database
  // window of that clip, recomputed under the same weights, is the query itself (distance 0)
  const auto& src = source_named("p2_jumping_jacks");
  auto s = stream_of(src);
  std::uint32_t c = 0;
  while (idx.clips[c].name != "p2_jumping_jacks") ++c;
  double start = -1;
  for (const auto& w : idx.windows)
    if (w.clip == c) start = w.start_s;  // one of the clip's database windows
  ASSERT_GE(start, 0.0);
  QueryOptions o;
  o.time_confidence.push_back({0.615, 1.415, 0.0f});  // between frames, so both sides weight the same frames
  o.top = 3;
  o.body_scale = &idx.clip_scale[c];  // measured as the database measured it
  o.rerank.windows_per_clip = 1000;   // every window of every candidate
  auto r = index_query(idx, s.frames, start - 1e-4, o);
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_FALSE(r->ranking.empty());
  EXPECT_EQ(idx.clips[r->ranking[0].clip].name, "p2_jumping_jacks");
  EXPECT_GT(r->ranking[0].score, 0.999) << "start " << start << " offset " << r->ranking[0].offset_s;
  for (std::size_t k = 1; k < r->ranking.size(); ++k) EXPECT_LE(r->ranking[k].score, r->ranking[k - 1].score);
  // and the database side really is weighted: with the forest alone it is not the same window
  QueryOptions forest_only = o;
  forest_only.rerank_time_weighted = false;
  auto f = index_query(idx, s.frames, start - 1e-4, forest_only);
  ASSERT_TRUE(f);
  EXPECT_NE(f->ranking[0].score, r->ranking[0].score);
}

TEST(Rerank, IndexFileKeepsTheClipBodies) {
  const auto& idx = embedded_index();
  auto back = index_deserialize(index_serialize(idx), "mem.idx");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->clip_positions.size(), idx.clip_positions.size());
  EXPECT_EQ(back->clip_frame_offset, idx.clip_frame_offset);
  ASSERT_EQ(back->clip_scale.size(), idx.clips.size());
  EXPECT_DOUBLE_EQ(back->clip_scale[3].arm[1], idx.clip_scale[3].arm[1]);
  // every clip's frames are there: as many as its 30 Hz body stream has
  const auto& src = source_named("p1_walk");
  std::uint32_t c = 0;
  while (idx.clips[c].name != "p1_walk") ++c;
  EXPECT_EQ(idx.clip_frame_offset[c + 1] - idx.clip_frame_offset[c], stream_of(src).frames.size());
}

TEST(OnTheSpot, WalkStepsInPlaceWithTheSameBones) {
  auto walk = stream_of(source_named("p1_walk"));
  const double travel = body_travel_speed(walk.frames);
  ASSERT_GT(travel, kMinTravelSpeed);
  auto spot = on_the_spot(walk.frames);
  ASSERT_EQ(spot.size(), walk.frames.size());
  EXPECT_LT(body_travel_speed(spot), 0.25 * travel);
  double reach_before = 0, reach_after = 0;
  for (std::size_t i = 0; i < spot.size(); ++i) {
    const auto& a = walk.frames[i];
    const auto& b = spot[i];
    for (auto [hip, knee, foot] : {std::tuple{J::left_hip, J::left_knee, J::left_foot}, std::tuple{J::right_hip, J::right_knee, J::right_foot}}) {
      EXPECT_NEAR(dist(b[hip], b[knee]), dist(a[hip], a[knee]), 1e-3f);    // thigh kept
      EXPECT_NEAR(dist(b[knee], b[foot]), dist(a[knee], a[foot]), 1e-3f);  // shank kept
      EXPECT_NEAR(dist(b[hip], b[foot]), dist(a[hip], a[foot]), 1e-3f);    // leg extension kept
      glm::vec3 ha = a[foot] - a[hip], hb = b[foot] - b[hip];
      reach_before += std::hypot(ha.x, ha.z);
      reach_after += std::hypot(hb.x, hb.z);
    }
    // the upper body is only shifted
    EXPECT_NEAR(dist(b[J::head], b[J::left_hand]), dist(a[J::head], a[J::left_hand]), 1e-4f);
  }
  EXPECT_LT(reach_after, 0.75 * reach_before);  // feet step under the hips instead of reaching
  // a performer who stays put gets no copy
  EXPECT_TRUE(on_the_spot(stream_of(source_named("p1_wave")).frames).empty());
}

TEST(CrossSensor, HeldOutPerformersThroughAnUnseenSensorModel) {
  auto models = shipped_sensor_models();
  ASSERT_TRUE(models) << models.error().message;
  ASSERT_GE(models->size(), 3u);
  const engine::anim::SensorModel* query_model = nullptr;
  std::vector<engine::anim::SensorModel> train;
  for (const auto& m : *models) (m.name == "msr3d" ? void(query_model = &m) : train.push_back(m));
  ASSERT_NE(query_model, nullptr);
  IndexSettings st;
  st.forest.trees = 32;
  st.sensor_models = train;
  st.sensor_copies = 3;
  EvalOptions o;
  o.run_dtw = false;
  o.queries_per_clip = 2;
  o.query_model = query_model;
  auto report = evaluate(embedded(), st, o);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_GE(report->methods.front().macro_top1, 0.90) << report->table();
}

TEST(StandInRealData, WeightingBothSidesBeatsTheUnweightedQuery) {
  ENGINE_REQUIRE_DATA(dir, "deepmimic_motions");
  auto sources = load_clip_sources(real_mocap_folders(test::data_dir()), {});
  ASSERT_TRUE(sources) << sources.error().message;
  IndexSettings st;
  auto report = evaluate_stand_in(*sources, st);
  ASSERT_TRUE(report) << report.error().message;
  ASSERT_EQ(report->methods.size(), 3u);
  const auto& plain = report->methods[0];
  const auto& reranked = report->methods[2];
  EXPECT_GE(report->queries, 10u);
  EXPECT_GT(reranked.class_top1, plain.class_top1) << report->table();
  EXPECT_GT(reranked.clip_top1, plain.clip_top1) << report->table();
}

TEST(RealKinectData, NoWindowIsRefused) {
  ENGINE_REQUIRE_DATA(dir, "msr_action3d");
  auto windows = real_windows_load(test::data_dir(), 2.0, RealSplit::validation);
  ASSERT_TRUE(windows) << windows.error().message;
  auto sources = load_clip_sources(real_mocap_folders(test::data_dir()), {});
  ASSERT_TRUE(sources) << sources.error().message;
  RealEvalConfig c;
  c.name = "default";
  auto report = evaluate_real(*sources, *windows, {c});
  ASSERT_TRUE(report) << report.error().message;
  const auto& row = report->rows.front();
  EXPECT_EQ(row.refused, 0u);
  EXPECT_GE(report->windows, 200u);
  // every dataset answers, and better than guessing
  EXPECT_EQ(row.datasets.size(), 3u);
  EXPECT_GT(row.all.top1, 3.0 * report->chance_top1) << report->table();
  // one answer per window (what `mosearch eval --answers` writes), agreeing with the pooled score
  ASSERT_EQ(row.answers.size(), report->windows);
  std::size_t first = 0, top3 = 0;
  for (const auto& a : row.answers) {
    ASSERT_NE(a.window, nullptr);
    EXPECT_TRUE(a.refusal.empty()) << a.window->file;
    EXPECT_EQ(a.top.size(), 3u) << a.window->file;
    const auto hit = std::find(a.top.begin(), a.top.end(), a.window->label);
    EXPECT_EQ(a.rank == 0, !a.top.empty() && a.top[0] == a.window->label) << a.window->file;
    first += a.rank == 0;
    top3 += hit != a.top.end();
  }
  EXPECT_NEAR(double(first) / double(row.answers.size()), row.all.top1, 1e-9);
  EXPECT_NEAR(double(top3) / double(row.answers.size()), row.all.top3, 1e-9);
}

namespace {
// A performer with other proportions: each limb scaled about the joint it hangs from, the whole
// body then scaled to `height_scale` (a child of about 1.2 m from a 1.7 m performer: 0.7).
std::vector<anim::BodyFrame> reproportioned(std::vector<anim::BodyFrame> frames, float legs, float arms, float height_scale) {
  for (auto& f : frames) {
    auto scale_chain = [&](J root, J mid, J end, float k) {
      glm::vec3 r = f[root], m = f[mid], e = f[end];
      f[mid] = r + (m - r) * k;
      f[end] = f[mid] + (e - m) * k;
    };
    scale_chain(J::left_hip, J::left_knee, J::left_foot, legs);
    scale_chain(J::right_hip, J::right_knee, J::right_foot, legs);
    scale_chain(J::left_shoulder, J::left_elbow, J::left_hand, arms);
    scale_chain(J::right_shoulder, J::right_elbow, J::right_hand, arms);
    for (auto& p : f.positions) p *= height_scale;
  }
  return frames;
}
}  // namespace

TEST(People, ChildrenAndTallAdultsFindTheSameActions) {
  const auto& idx = embedded_index();
  int same = 0, total = 0;
  for (const char* cls : {"walk", "run", "jump", "crouch", "kick", "punch", "wave", "throw", "bow", "jumping_jacks"}) {
    auto s = assets::body_stream_load(library() / "streams" / (std::string("p5_") + cls + ".csv")).value();
    auto adult = index_query(idx, s.frames, -1, {});
    ASSERT_TRUE(adult) << adult.error().message;
    // a child: shorter legs and arms for the body, 0.7x overall; a tall adult: longer legs, 1.15x
    for (auto body : {reproportioned(s.frames, 0.75f, 0.8f, 0.7f), reproportioned(s.frames, 1.2f, 1.15f, 1.15f)}) {
      auto r = index_query(idx, body, -1, {});
      ASSERT_TRUE(r) << r.error().message;
      same += idx.clips[r->ranking[0].clip].label == idx.clips[adult->ranking[0].clip].label;
      ++total;
    }
  }
  EXPECT_GE(same, total - 2) << same << "/" << total;
}

// An index whose checksum is right but whose stored bodies or settings are wrong is refused on
// load instead of being read past its end (review finding: an offset whose product wraps).
TEST(IndexValidation, WrongClipBodiesAndSettingsAreRefused) {
  const auto& good = embedded_index();
  auto refused = [](MotionIndex bad) {
    auto r = index_deserialize(index_serialize(bad), "crafted.idx");
    return !r && r.error().message.find("crafted.idx") != std::string::npos;
  };
  {
    MotionIndex bad = good;
    bad.clip_positions.resize(bad.clip_positions.size() + 1);  // not a whole number of 15-joint frames
    EXPECT_TRUE(refused(bad));
  }
  {
    MotionIndex bad = good;
    bad.clip_frame_offset.back() = 17216961135462248176ull;  // x 15 wraps around 2^64
    EXPECT_TRUE(refused(bad));
  }
  {
    MotionIndex bad = good;
    bad.clip_scale[0].arm[1] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(refused(bad));
  }
  {
    MotionIndex bad = good;
    bad.clip_scale[2].thigh[0] = 0.0;
    EXPECT_TRUE(refused(bad));
  }
  {
    MotionIndex bad = good;
    bad.windows[0].start_s = 1e6f;  // past its clip's frames
    EXPECT_TRUE(refused(bad));
  }
  {
    MotionIndex bad = good;
    bad.windows[1].start_s = -0.5f;
    EXPECT_TRUE(refused(bad));
  }
  {
    MotionIndex bad = good;
    bad.settings.fps = 0.0;
    EXPECT_TRUE(refused(bad));
  }
  EXPECT_TRUE(index_deserialize(index_serialize(good), "good.idx"));
}

TEST(OnTheSpot, DegenerateLegsAreLeftAlone) {
  auto walk = stream_of(source_named("p1_walk"));
  for (auto& f : walk.frames) f[J::left_knee] = f[J::left_hip], f[J::left_foot] = f[J::left_hip];  // no left leg length
  auto spot = on_the_spot(walk.frames);
  ASSERT_FALSE(spot.empty());
  for (const auto& f : spot)
    for (const auto& p : f.positions) ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
}
