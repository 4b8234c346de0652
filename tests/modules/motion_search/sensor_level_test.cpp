// A sensor on a shelf or on the floor: its tilt is measured from the performer's upright frames
// and the stream turned level before its features are taken; a level sensor, a bow and a stream
// with too few upright frames are left as they are.

#include <motion_search/motion_index.hpp>
#include <motion_search/sensor_level.hpp>

#include "embedded_library.hpp"

#include <gtest/gtest.h>

#include <glm/gtc/quaternion.hpp>

#include <cmath>

using namespace motion_search;
using engine::anim::BodyFrame;
using J = engine::anim::BodyJoint;

namespace {
constexpr float kPi = 3.14159265f;

// A person standing 3 m in front of a level sensor, waving the right hand, 30 Hz; `bow` bends the
// trunk (and the arms with it) forward about the hips by that many degrees.
std::vector<BodyFrame> standing(std::size_t n, float bow_deg = 0.0f) {
  std::vector<BodyFrame> out(n);
  const glm::vec3 hips_mid(0, 0.95f, 3.0f);
  const glm::quat bend = glm::angleAxis(bow_deg * kPi / 180.0f, glm::vec3(-1, 0, 0));  // head towards the sensor
  for (std::size_t i = 0; i < n; ++i) {
    BodyFrame& f = out[i];
    f.time_s = double(i) / 30.0;
    const float t = float(f.time_s), wave = 0.25f * std::sin(2.0f * kPi * 1.5f * t);
    auto upper = [&](glm::vec3 p) { return hips_mid + bend * (p - hips_mid); };
    f[J::head] = upper({0, 1.70f, 3.0f});
    f[J::neck] = upper({0, 1.50f, 3.0f});
    f[J::torso] = upper({0, 1.22f, 3.0f});
    f[J::left_shoulder] = upper({-0.2f, 1.45f, 3.0f});
    f[J::right_shoulder] = upper({0.2f, 1.45f, 3.0f});
    f[J::left_elbow] = upper({-0.25f, 1.17f, 3.0f});
    f[J::left_hand] = upper({-0.27f, 0.92f, 2.97f});
    f[J::right_elbow] = upper({0.45f, 1.45f, 3.0f});
    f[J::right_hand] = upper({0.45f + wave, 1.72f, 2.95f});
    f[J::left_hip] = {-0.1f, 0.95f, 3.0f};
    f[J::right_hip] = {0.1f, 0.95f, 3.0f};
    f[J::left_knee] = {-0.1f, 0.52f, 3.0f};
    f[J::right_knee] = {0.1f, 0.52f, 3.0f};
    f[J::left_foot] = {-0.1f, 0.08f, 3.0f};
    f[J::right_foot] = {0.1f, 0.08f, 3.0f};
    f.confidence.fill(1.0f);
  }
  return out;
}

// The frames as a sensor turned by `r` about its origin sees them.
std::vector<BodyFrame> turned(std::vector<BodyFrame> frames, const glm::mat3& r) {
  for (auto& f : frames)
    for (auto& p : f.positions) p = r * p;
  return frames;
}

glm::mat3 about(glm::vec3 axis, float deg) { return glm::mat3_cast(glm::angleAxis(deg * kPi / 180.0f, glm::normalize(axis))); }
}  // namespace

TEST(SensorLevel, MeasuresTheTiltOfASensorFromTheBody) {
  const auto frames = standing(60);
  auto level = sensor_level_estimate(frames);
  ASSERT_TRUE(level);
  EXPECT_NEAR(level->tilt_deg, 0.0, 1e-3);
  EXPECT_FALSE(level->applies);
  EXPECT_EQ(level->frames_used, 60u);
  // tilted 20 degrees about x (looking up), and 25 degrees the other way about an axis that also
  // rolls it
  for (const auto& [axis, deg] : {std::pair{glm::vec3(1, 0, 0), 20.0f}, std::pair{glm::vec3(1, 0, 0.5f), -25.0f}}) {
    const glm::mat3 r = about(axis, deg);
    auto t = sensor_level_estimate(turned(frames, r));
    ASSERT_TRUE(t);
    EXPECT_NEAR(t->tilt_deg, std::fabs(deg), 0.01);
    EXPECT_TRUE(t->applies);
    const glm::vec3 truth = r * glm::vec3(0, 1, 0);
    EXPECT_NEAR(glm::dot(t->up, truth), 1.0f, 1e-5f);
    // its rotation takes every joint back where the level sensor saw it
    const glm::mat3 back = t->rotation();
    const auto tf = turned(frames, r);
    for (std::size_t j = 0; j < engine::anim::kBodyJoints; ++j) {
      const glm::vec3 p = back * tf[5].positions[j], q = frames[5].positions[j];
      EXPECT_NEAR(glm::length(p - q), 0.0f, 1e-4f) << engine::anim::body_joint_name(j);
    }
  }
}

TEST(SensorLevel, TheMedianIgnoresAMinorityOfOtherFrames) {
  // 20 frames seen 20 degrees tilted and 9 seen level (a person leaning for a moment, jitter):
  // the median is the majority's tilt, where a mean would give about 14 degrees
  const glm::mat3 r = about({1, 0, 0}, 20.0f);
  auto frames = turned(standing(20), r);
  const auto level = standing(9);
  frames.insert(frames.begin() + 5, level.begin(), level.end());
  auto t = sensor_level_estimate(frames);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->frames_used, 29u);
  EXPECT_NEAR(t->tilt_deg, 20.0, 0.01);
  // an even count: the two middle values' mean (10 and 10 frames at 10 and 20 degrees: 15)
  auto even = turned(standing(10), about({1, 0, 0}, 10.0f));
  const auto more = turned(standing(10), r);
  even.insert(even.end(), more.begin(), more.end());
  auto e = sensor_level_estimate(even);
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->tilt_deg, 15.0, 0.2);  // the median of the components, not of the angles
}

TEST(SensorLevel, ABowIsNotATiltAndTooFewUprightFramesMeasureNothing) {
  // bowing 40 degrees: the trunk leans against straight legs; those frames are not upright
  EXPECT_FALSE(sensor_level_estimate(standing(60, 40.0f)));
  auto mixed = standing(20);
  const auto bowing = standing(40, 40.0f);
  mixed.insert(mixed.end(), bowing.begin(), bowing.end());
  auto level = sensor_level_estimate(mixed);
  ASSERT_TRUE(level);
  EXPECT_EQ(level->frames_used, 20u);
  EXPECT_NEAR(level->tilt_deg, 0.0, 1e-3);
  // 14 upright frames are too few (under half a second); an inferred knee (NiTE's 0.5) does not count
  EXPECT_FALSE(sensor_level_estimate(standing(14)));
  EXPECT_TRUE(sensor_level_estimate(standing(15)));
  auto inferred = standing(60);
  for (auto& f : inferred) f.confidence[std::size_t(J::left_knee)] = 0.5f;
  EXPECT_FALSE(sensor_level_estimate(inferred));
}

TEST(SensorLevel, ATiltedSensorsQueryGivesTheLevelSensorsFeatures) {
  const auto index = test_fixture::embedded_index(16);
  const auto frames = standing(60);
  const auto tilted = turned(frames, about({1, 0, 0}, 22.0f));
  QueryOptions o;
  auto level = query_features(*index, frames, 0.0, o);
  auto fixed = query_features(*index, tilted, 0.0, o);
  o.level_sensor = false;
  auto raw = query_features(*index, tilted, 0.0, o);
  ASSERT_TRUE(level && fixed && raw);
  EXPECT_FALSE(level->usable.levelled);
  EXPECT_NEAR(level->usable.sensor_tilt_deg, 0.0, 1e-3);
  EXPECT_TRUE(fixed->usable.levelled);
  EXPECT_NEAR(fixed->usable.sensor_tilt_deg, 22.0, 0.01);
  EXPECT_FALSE(raw->usable.levelled);
  EXPECT_EQ(raw->usable.sensor_tilt_deg, -1.0);  // not measured
  ASSERT_EQ(level->values.size(), fixed->values.size());
  double fixed_err = 0, raw_err = 0;
  for (std::size_t i = 0; i < level->values.size(); ++i) {
    EXPECT_EQ(std::isnan(fixed->values[i]), std::isnan(level->values[i])) << i;
    if (std::isnan(level->values[i])) continue;
    fixed_err = std::max(fixed_err, double(std::fabs(fixed->values[i] - level->values[i])));
    raw_err = std::max(raw_err, double(std::fabs(raw->values[i] - level->values[i])));
  }
  EXPECT_LT(fixed_err, 1e-3);
  EXPECT_GT(raw_err, 0.1);  // the tilt changes the features when left in
  // rankers that read frames (DTW) get the window as the features saw it: levelled, the level
  // sensor's joints; as recorded, the tilted ones
  std::vector<BodyFrame> buf;
  auto with_buf = query_features(*index, tilted, 0.0, QueryOptions{}, nullptr, nullptr, &buf);
  ASSERT_TRUE(with_buf);
  const auto win = query_window(*with_buf, tilted, buf);
  ASSERT_EQ(win.size(), with_buf->usable.frames);
  for (std::size_t j = 0; j < engine::anim::kBodyJoints; ++j)
    EXPECT_NEAR(glm::length(win[3].positions[j] - frames[with_buf->first_frame + 3].positions[j]), 0.0f, 1e-4f);
  const auto as_recorded = query_window(*raw, tilted, buf);
  EXPECT_EQ(as_recorded.data(), tilted.data() + raw->first_frame);
  // a measured vertical from elsewhere (the engine module's performer) is used as given
  SensorLevel given = *sensor_level_estimate(frames);
  o.level_sensor = true;
  o.sensor_level = &given;
  auto kept = query_features(*index, tilted, 0.0, o);
  ASSERT_TRUE(kept);
  EXPECT_FALSE(kept->usable.levelled);
}
