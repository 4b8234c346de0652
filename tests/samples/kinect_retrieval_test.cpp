// End to end, headless: recorded streams of the held-out performer go into the main demo; the
// expected class is retrieved, rendered frames change over time, the character moves, and the
// run's results.json matches a standalone query of the index on the same window.

#include <motion_search/motion_index.hpp>

#include <engine/assets/body_stream_io.hpp>
#include <engine/core/fs.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include <fmt/core.h>

#include <algorithm>
#include <cstdlib>

using namespace engine;

TEST(KinectRetrievalDemo, HeadlessRunRetrievesAndMatchesStandaloneQueries) {
  auto out = test::temp_dir() / "run";
  auto streams = test::source_dir() / "assets" / "motion" / "streams";
  std::string cmd = std::string(ENGINE_KINECT_RETRIEVAL) + " --headless --validation --width 320 --height 240 --png-every 10 --out " +
                    out.string() + " --stream " + (streams / "p5_kick.csv").string() + " --stream " +
                    (streams / "p5_bow.csv").string() + " > " + (out.parent_path() / "log.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << core::read_file(out.parent_path() / "log.txt").value_or("");
  // stream switches: no failed query, no warning
  const auto log = core::read_file(out.parent_path() / "log.txt").value_or("");
  EXPECT_EQ(log.find("query failed"), std::string::npos) << log;
  EXPECT_EQ(log.find("[warn]"), std::string::npos) << log;
  auto text = core::read_file(out / "results.json");
  ASSERT_TRUE(text);
  auto j = nlohmann::json::parse(*text);
  ASSERT_GE(j["queries"].size(), 3u);
  auto index = motion_search::index_load(out / "embedded.idx");
  ASSERT_TRUE(index) << index.error().message;
  int correct = 0;
  for (const auto& q : j["queries"]) {
    ASSERT_FALSE(q["results"].empty());
    correct += q["results"][0]["label"] == q["expected"];
    // the same window through the library gives the same ranking
    auto s = assets::body_stream_load(q["stream"].get<std::string>()).value();
    // the module measured the performer over every frame seen of them: the query used that size
    ASSERT_FALSE(q["body_scale"].is_null());
    motion_search::BodyScale bs;
    const auto& jb = q["body_scale"];
    bs.height = jb["height"].get<double>();
    bs.arm = jb["arm"].get<std::array<double, 2>>();
    bs.leg = jb["leg"].get<std::array<double, 2>>();
    bs.upper_arm = jb["upper_arm"].get<std::array<double, 2>>();
    bs.thigh = jb["thigh"].get<std::array<double, 2>>();
    bs.head = jb["head"].get<double>();
    bs.frames_used = jb["frames_used"].get<std::size_t>();
    motion_search::QueryOptions qo;
    qo.body_scale = &bs;
    auto r = motion_search::index_query(*index, s.frames, q["window"]["start_s"].get<double>(), qo).value();
    ASSERT_EQ(r.ranking.size(), q["results"].size());
    double prev = 2.0;
    for (std::size_t k = 0; k < r.ranking.size(); ++k) {
      const auto& e = q["results"][k];
      EXPECT_EQ(index->clips[r.ranking[k].clip].name, e["clip"].get<std::string>());
      EXPECT_NEAR(r.ranking[k].score, e["score"].get<double>(), 1e-9);
      EXPECT_NEAR(r.ranking[k].label_score, e["label_score"].get<double>(), 1e-9);
      EXPECT_NEAR(r.ranking[k].clip_score, e["clip_score"].get<double>(), 1e-9);
      EXPECT_LE(e["score"].get<double>(), prev);
      prev = e["score"].get<double>();
    }
    EXPECT_EQ(q["usable"]["frames"].get<std::size_t>(), r.usable.frames);
    EXPECT_NEAR(q["usable"]["height_m"].get<double>(), bs.height, 1e-9);
    for (const char* key : {"body_frames", "coverage", "body_fraction", "mean_joint_confidence"}) EXPECT_TRUE(q["usable"].contains(key));
    EXPECT_TRUE(std::isfinite(q["latency_ms"].get<double>()));  // recorded; timing is measured in bench/
    EXPECT_GE(q["latency_ms"].get<double>(), 0.0);
    // the character's pose follows the clip: within a degree a second after the transition
    if (q["follow_error_deg"].get<double>() >= 0) {
      EXPECT_LT(q["follow_error_deg"].get<double>(), 1.0);
    }
  }
  EXPECT_GE(correct, int(j["queries"].size()) - 1);
  // and the standalone command line on the first query's window agrees with the library there (the
  // CLI measures the body from the window itself: the library with no performer size)
  const auto& q0 = j["queries"][0];
  std::string qcmd = std::string(ENGINE_MOSEARCH) + " query --index " + (out / "embedded.idx").string() + " " +
                     q0["stream"].get<std::string>() + " --start-s " + fmt::format("{:.6f}", q0["window"]["start_s"].get<double>()) +
                     " --json > " + (out.parent_path() / "q.json").string();
  ASSERT_EQ(std::system(qcmd.c_str()), 0);
  auto cli = nlohmann::json::parse(core::read_file(out.parent_path() / "q.json").value());
  auto s0 = assets::body_stream_load(q0["stream"].get<std::string>()).value();
  auto lib = motion_search::index_query(*index, s0.frames, q0["window"]["start_s"].get<double>(), {}).value();
  ASSERT_EQ(cli["results"].size(), lib.ranking.size());
  EXPECT_EQ(cli["results"][0]["clip"], q0["results"][0]["clip"]);
  for (std::size_t k = 0; k < cli["results"].size(); ++k) {
    EXPECT_EQ(cli["results"][k]["clip"], index->clips[lib.ranking[k].clip].name);
    EXPECT_NEAR(cli["results"][k]["score"].get<double>(), lib.ranking[k].score, 1e-9);
    EXPECT_NEAR(cli["results"][k]["offset_s"].get<double>(), lib.ranking[k].offset_s, 1e-6);
  }
  // rendered frames change over time
  auto a = core::read_file(out / "frame_00000.png"), b = core::read_file(out / "frame_00100.png");
  ASSERT_TRUE(a && b);
  EXPECT_NE(*a, *b);
  EXPECT_TRUE(std::filesystem::exists(out / "contact_sheet.png"));
}

TEST(KinectRetrievalDemo, DepthReplayRetrievesTheClipsAction) {
  // the sensor path without a sensor: a clip drawn as a Kinect's depth, tracked by the shipped
  // depth tracker, captured and searched; the kick is retrieved, and the depth is kept as a
  // fakenect recording of every drawn frame
  const auto model = test::source_dir() / "assets" / "bodytrack" / "body_parts.forest";
  if (!std::filesystem::exists(model)) GTEST_SKIP() << "no shipped tracker model at " << model;
  auto out = test::temp_dir() / "run";
  const auto clips = test::source_dir() / "assets" / "motion" / "clips";
  const auto clip = clips / "p4_kick.bvh";  // performer 4: never trains the tracker
  // a small library (its tracked copies are drawn three times each: minutes under a sanitizer for
  // the whole embedded library), labelled by file name
  const auto library = out.parent_path() / "library";
  std::filesystem::create_directories(library);
  for (const char* name : {"p1_kick", "p2_kick", "p3_kick", "p1_walk", "p2_walk", "p1_run", "p2_wave"})
    std::filesystem::copy_file(clips / (std::string(name) + ".bvh"), library / (std::string(name) + ".bvh"));
  std::string cmd = std::string(ENGINE_KINECT_RETRIEVAL) + " --headless --validation --width 320 --height 240 --png-every 30 --out " +
                    out.string() + " --library " + library.string() + " --depth-replay " + clip.string() + " > " +
                    (out.parent_path() / "log.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << core::read_file(out.parent_path() / "log.txt").value_or("");
  const auto log = core::read_file(out.parent_path() / "log.txt").value_or("");
  EXPECT_NE(log.find("bodies from the depth tracker"), std::string::npos) << log;
  // searched in an index that has seen what the tracker makes of each clip: every clip's windows
  // through the tracker at the three copy sizes beside the simulated sensors' copies
  EXPECT_NE(log.find("indexed the library " + library.string() + " and its tracked copies into"), std::string::npos) << log;
  std::filesystem::path tracked_file;
  for (const auto& e : std::filesystem::directory_iterator(out))
    if (e.path().filename().string().ends_with("_tracked.idx")) tracked_file = e.path();
  auto tracked = motion_search::index_load(tracked_file);
  ASSERT_TRUE(tracked) << tracked_file << ": " << tracked.error().message;
  EXPECT_EQ(tracked->clips.size(), 7u);
  const auto sensed = std::count(tracked->sample_kind.begin(), tracked->sample_kind.end(), std::uint8_t(motion_search::SampleKind::sensor));
  EXPECT_EQ(std::size_t(sensed), tracked->windows.size() * std::size_t(tracked->settings.sensor_copies + 3)) << "copies per window";
  auto text = core::read_file(out / "results.json");
  ASSERT_TRUE(text);
  auto j = nlohmann::json::parse(*text);
  ASSERT_GE(j["queries"].size(), 2u) << log;
  int kicks = 0;
  for (const auto& q : j["queries"]) {
    EXPECT_EQ(q["expected"], "kick");  // from assets/motion/labels.csv
    ASSERT_FALSE(q["results"].empty());
    kicks += q["results"][0]["label"] == "kick";
  }
  EXPECT_GE(kicks * 3, int(j["queries"].size()) * 2) << log;
  // the clip's 150 frames at 30 Hz, one fakenect depth file each
  auto index = core::read_file(out / "depth_replay" / "INDEX.txt");
  ASSERT_TRUE(index) << index.error().message;
  EXPECT_EQ(std::count(index->begin(), index->end(), '\n'), 150);
}
