// End to end, headless: the gameplay sample on three recorded streams of the held-out performer.
// What it wrote is checked against values computed here from the inputs themselves:
//   - the live character's bones point where the performer's bones point in the body frame it
//     shows (their angle to the vertical, which neither the heading nor the scale changes), and
//     its hips travel the performer's path scaled by the ratio of leg lengths;
//   - every closed window starts a clip on the other character whose label is the performed
//     stream's own label (all but one), and a second later that character holds the clip's pose
//     at the traced time (the clip retargeted here onto the same glTF skeleton);
//   - the frames are written and change over time.

#include <motion_search/motion_index.hpp>

#include <engine/anim/retarget.hpp>
#include <engine/assets/body_stream_io.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/core/fs.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>

using namespace engine;
using J = anim::BodyJoint;

namespace {

using Body = std::array<glm::vec3, anim::kBodyJoints>;

// the bones the puppet swings to the performer's directions (the retarget's chain)
constexpr std::pair<J, J> kBones[] = {
    {J::torso, J::neck},           {J::neck, J::head},          {J::left_shoulder, J::left_elbow}, {J::left_elbow, J::left_hand},
    {J::right_shoulder, J::right_elbow}, {J::right_elbow, J::right_hand}, {J::left_hip, J::left_knee},  {J::left_knee, J::left_foot},
    {J::right_hip, J::right_knee},   {J::right_knee, J::right_foot},
};

glm::vec3 at(const Body& b, J j) { return b[std::size_t(j)]; }

// angle of a bone to the vertical, degrees
double elevation_deg(glm::vec3 a, glm::vec3 b) {
  glm::vec3 d = glm::normalize(b - a);
  return glm::degrees(std::acos(std::clamp(double(d.y), -1.0, 1.0)));
}

Body body_of(const nlohmann::json& j) {
  Body b{};
  for (std::size_t k = 0; k < anim::kBodyJoints; ++k) b[k] = glm::vec3(j[k][0].get<float>(), j[k][1].get<float>(), j[k][2].get<float>());
  return b;
}

glm::vec3 hip_centre(const Body& b) { return 0.5f * (at(b, J::left_hip) + at(b, J::right_hip)); }

float leg_length(const Body& b) {
  auto leg = [&](J h, J k, J f) { return glm::length(at(b, k) - at(b, h)) + glm::length(at(b, f) - at(b, k)); };
  return 0.5f * (leg(J::left_hip, J::left_knee, J::left_foot) + leg(J::right_hip, J::right_knee, J::right_foot));
}

bool tracked(const anim::BodyFrame& f, J j) { return f.conf(j) > 0.0f && std::isfinite(f[j].x); }

}  // namespace

TEST(GameplayPrototype, LiveCharacterFollowsTheBodyAndTheOtherPlaysTheRetrievedClip) {
  const auto out = test::temp_dir() / "run";
  const auto streams_dir = test::source_dir() / "assets" / "motion" / "streams";
  const std::vector<std::string> names = {"p5_kick.csv", "p5_wave.csv", "p5_bow.csv"};
  std::filesystem::path clip_character = test::data_dir() / "gltf_humanoids" / "RobotExpressive" / "RobotExpressive.glb";
  if (test::data_dir().empty() || !std::filesystem::exists(clip_character)) {
    test::report_partial_skip("../shared/data/gltf_humanoids is absent: the clip character is the default one");
    clip_character = test::source_dir() / "assets" / "characters" / "humanoid.glb";
  }
  std::vector<std::string> args = {"--headless", "--validation", "--width", "320", "--height", "240", "--png-every", "10",
                                   "--out", out.string(), "--clip-character", clip_character.string()};
  for (const auto& n : names) args.insert(args.end(), {"--stream", (streams_dir / n).string()});
  auto run = test::run_tool(ENGINE_GAMEPLAY_PROTOTYPE, args);
  ASSERT_EQ(run.rc, 0) << run.out << run.err;
  EXPECT_EQ(run.err.find("[warn]"), std::string::npos) << run.err;

  std::map<std::string, anim::BodyStream> streams;
  for (const auto& n : names) streams[(streams_dir / n).string()] = assets::body_stream_load(streams_dir / n).value();
  auto trace = nlohmann::json::parse(core::read_file(out / "trace.json").value());
  ASSERT_EQ(trace["traces"].size(), 2u);
  const nlohmann::json* live = nullptr;
  const nlohmann::json* clip = nullptr;
  for (const auto& t : trace["traces"]) (t["name"] == "live" ? live : clip) = &t["samples"];
  ASSERT_TRUE(live && clip);
  ASSERT_EQ(live->size(), clip->size());
  ASSERT_GT(live->size(), 300u);

  // 1. the live character: each sample's bones against the performer's frame it shows (found by
  // its time in the stream's own clock), and the same against the frame half a second earlier,
  // which must not fit: the check tells a live puppet from a late or frozen one
  double worst = 0, sum = 0, lagged_sum = 0;
  std::size_t bones = 0, lagged_bones = 0, shown = 0;
  struct Segment {
    Body first_char;
    anim::BodyFrame first_perf;
    bool set = false;
  };
  std::map<std::uint64_t, Segment> segments;
  double path_worst = -1e9;  // the largest excess over the tolerance (negative: within it everywhere)
  for (const auto& s : *live) {
    if (!s.contains("body_source")) continue;
    const auto& st = streams.at(s["body_source"].get<std::string>());
    const double stream_t = s["body_time_s"].get<double>() - s["input_started_s"].get<double>() + st.frames.front().time_s;
    auto it = std::find_if(st.frames.begin(), st.frames.end(), [&](const anim::BodyFrame& f) { return std::abs(f.time_s - stream_t) < 1e-6; });
    ASSERT_NE(it, st.frames.end()) << "no stream frame at " << stream_t;
    ++shown;
    const Body ch = body_of(s["body"]);
    for (const auto& [a, b] : kBones) {
      if (!tracked(*it, a) || !tracked(*it, b)) continue;
      const double e = std::abs(elevation_deg(at(ch, a), at(ch, b)) - elevation_deg((*it)[a], (*it)[b]));
      worst = std::max(worst, e), sum += e, ++bones;
      auto earlier = std::lower_bound(st.frames.begin(), st.frames.end(), it->time_s - 0.5,
                                      [](const anim::BodyFrame& f, double t) { return f.time_s < t; });
      if (earlier != it && tracked(*earlier, a) && tracked(*earlier, b))
        lagged_sum += std::abs(elevation_deg(at(ch, a), at(ch, b)) - elevation_deg((*earlier)[a], (*earlier)[b])), ++lagged_bones;
    }
    // the hips' path: from the performance's first shown frame, scaled by the leg ratio
    auto& seg = segments[s["performances"].get<std::uint64_t>()];
    if (!seg.set) {
      seg = {ch, *it, true};
      continue;
    }
    const float scale = leg_length(seg.first_char) / leg_length(seg.first_perf.positions);
    glm::vec3 dc = hip_centre(ch) - hip_centre(seg.first_char);
    glm::vec3 dp = (0.5f * ((*it)[J::left_hip] + (*it)[J::right_hip]) - 0.5f * (seg.first_perf[J::left_hip] + seg.first_perf[J::right_hip])) * scale;
    const double expected = std::hypot(dp.x, dp.z), got = std::hypot(dc.x, dc.z);
    path_worst = std::max(path_worst, std::abs(got - expected) - (0.02 + 0.05 * expected));
  }
  std::printf("live: %zu frames shown, %zu bones: worst %.4f deg, mean %.5f deg; half a second late: mean %.2f deg; path excess %.4f m\n",
              shown, bones, worst, sum / double(std::max<std::size_t>(bones, 1)), lagged_sum / double(std::max<std::size_t>(lagged_bones, 1)),
              path_worst);
  ASSERT_GT(shown, 300u);
  ASSERT_GT(bones, 2000u);
  EXPECT_EQ(segments.size(), names.size());  // one performance per stream
  // the retarget matches directions exactly; float rounding is all that is left
  EXPECT_LT(worst, 0.5) << "largest bone-angle difference, degrees";
  EXPECT_LT(sum / double(bones), 0.05);
  ASSERT_GT(lagged_bones, 1000u);
  EXPECT_GT(lagged_sum / double(lagged_bones), 20.0 * std::max(sum / double(bones), 0.05))
      << "the body half a second earlier fits as well: the comparison cannot tell";
  EXPECT_LE(path_worst, 0.0) << "hips off the performer's scaled path by this much beyond 2 cm + 5%";

  // 2. the other character: each play is a window's retrieved clip
  auto index = motion_search::index_load(out / "embedded.idx");
  ASSERT_TRUE(index) << index.error().message;
  auto skeleton = assets::gltf_load_skeleton(clip_character).value();
  auto retargeter = anim::retarget_prepare(skeleton).value();
  std::uint64_t plays = 0;
  int matching = 0, followed = 0, checked = 0;
  for (std::size_t k = 0; k < clip->size(); ++k) {
    const auto& s = (*clip)[k];
    if (!s.contains("plays") || s["plays"].get<std::uint64_t>() == plays) continue;
    plays = s["plays"].get<std::uint64_t>();
    const std::string name = s["clip"].get<std::string>();
    auto ic = std::find_if(index->clips.begin(), index->clips.end(), [&](const motion_search::IndexClip& c) { return c.name == name; });
    ASSERT_NE(ic, index->clips.end()) << name;
    // the window held the stream the performer was in when it closed
    const auto& performed = streams.at((*live)[k]["body_source"].get<std::string>());
    matching += ic->label == performed.meta_value("label");
    // a second later (8 blend half-lives) the character holds the clip's own pose at the traced time
    const std::size_t later = k + 30;
    if (later >= clip->size() || (*clip)[later]["plays"].get<std::uint64_t>() != plays) continue;
    auto source = motion_search::load_index_clip(*ic).value();
    anim::RetargetOptions o;
    o.fps = 30.0;
    auto on_rig = anim::retarget_clip(retargeter, source, o).value();
    auto pose = anim::clip_sample(on_rig, (*clip)[later]["clip_time_s"].get<double>());
    std::vector<glm::vec3> gp(skeleton.size());
    std::vector<glm::quat> gr(skeleton.size());
    anim::forward_kinematics(gp, gr, skeleton, pose);
    const Body want = anim::body_positions(retargeter.target_map, gp, gr), got = body_of((*clip)[later]["body"]);
    double worst_play = 0;
    for (const auto& [a, b] : kBones) worst_play = std::max(worst_play, std::abs(elevation_deg(at(got, a), at(got, b)) - elevation_deg(at(want, a), at(want, b))));
    ++checked;
    followed += worst_play < 2.0;
    // and the clip runs at its own pace meanwhile
    EXPECT_NEAR((*clip)[later]["clip_time_s"].get<double>() - (*clip)[later - 1]["clip_time_s"].get<double>(), 1.0 / 30.0, 1e-6);
  }
  std::printf("clip: %llu plays, %d with the performed label, %d of %d checked hold the clip's pose\n", static_cast<unsigned long long>(plays),
              matching, followed, checked);
  EXPECT_GE(plays, 5u);  // three streams, two windows or more each
  EXPECT_GE(matching, int(plays) - 1) << matching << " of " << plays << " plays match the performed label";
  ASSERT_GE(checked, 3);
  EXPECT_EQ(followed, checked);

  // 3. frames: every 10th written, and they change
  std::size_t pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(out)) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, (live->size() - 1) / 10 + 1);
  auto a = core::read_file(out / "frame_00000.png"), b = core::read_file(out / "frame_00200.png");
  ASSERT_TRUE(a && b);
  EXPECT_NE(*a, *b);
}
