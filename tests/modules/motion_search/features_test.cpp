#include <motion_search/feature_layout.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace motion_search;
using engine::anim::BodyFrame;
using J = engine::anim::BodyJoint;

namespace {
// Facing +z, the performer's left at +x. Height by the bone path: 0.2 + 0.3 + 0.25 + 0.8 = 1.55.
BodyFrame tpose(float raise_left_deg = 0.0f) {
  BodyFrame f;
  auto set = [&](J j, glm::vec3 p) { f[j] = p, f.confidence[std::size_t(j)] = 1.0f; };
  set(J::head, {0, 1.65f, 0});
  set(J::neck, {0, 1.45f, 0});
  set(J::torso, {0, 1.15f, 0});
  set(J::left_shoulder, {0.2f, 1.45f, 0});
  set(J::right_shoulder, {-0.2f, 1.45f, 0});
  float a = glm::radians(raise_left_deg);
  set(J::left_elbow, {0.2f + 0.3f * std::cos(a), 1.45f + 0.3f * std::sin(a), 0});
  set(J::left_hand, {0.2f + 0.6f * std::cos(a), 1.45f + 0.6f * std::sin(a), 0});
  set(J::right_elbow, {-0.5f, 1.45f, 0});
  set(J::right_hand, {-0.8f, 1.45f, 0});
  set(J::left_hip, {0.1f, 0.9f, 0});
  set(J::right_hip, {-0.1f, 0.9f, 0});
  set(J::left_knee, {0.1f, 0.5f, 0});
  set(J::right_knee, {-0.1f, 0.5f, 0});
  set(J::left_foot, {0.1f, 0.1f, 0});
  set(J::right_foot, {-0.1f, 0.1f, 0});
  return f;
}
std::vector<BodyFrame> repeat(const BodyFrame& f, int n) {
  std::vector<BodyFrame> v(std::size_t(n), f);
  for (int i = 0; i < n; ++i) v[std::size_t(i)].time_s = i / 30.0;
  return v;
}
std::vector<float> features(const std::vector<BodyFrame>& frames, Layout layout = Layout::motion,
                            std::vector<TimeConfidence> tc = {}, bool literal = false, std::vector<float>* conf = nullptr) {
  auto h = stream_body_height(frames).value();
  auto ff = frame_features(frames, h);
  std::size_t n = feature_table(layout).size();
  std::vector<float> v(n), c(n);
  WindowOptions o;
  o.layout = layout;
  o.time_confidence = std::move(tc);
  o.literal_eq3 = literal;
  window_features(v, c, ff, 0, frames.size(), o);
  if (conf) *conf = c;
  return v;
}
}  // namespace

TEST(FeatureLayout, TablesHaveTheDocumentedSizes) {
  EXPECT_EQ(feature_table(Layout::paper).size(), 25u);
  EXPECT_EQ(feature_table(Layout::motion).size(), 80u);
  EXPECT_EQ(feature_table(Layout::limbs).size(), 37u * 3 + 5 + 15);
  for (const auto& d : feature_table(Layout::motion)) {
    EXPECT_FALSE(d.joints.empty()) << d.name;
    EXPECT_GE(d.parts.size(), 1u);
    EXPECT_LE(d.parts.size(), 2u);
  }
}

TEST(Features, HeightFromBonePath) {
  EXPECT_NEAR(stream_body_height(repeat(tpose(), 3)).value(), 1.55, 1e-6);
}

TEST(Features, TposeHandComputed) {
  auto v = features(repeat(tpose(), 10), Layout::paper);
  const float h = 1.55f;
  // left hand 0.6 m to the performer's left of the shoulder: body x (toward the right) = -0.6
  EXPECT_NEAR(v[0], -0.6f / h, 1e-6f);
  EXPECT_NEAR(v[1], 0.0f, 1e-6f);
  EXPECT_NEAR(v[2], 0.0f, 1e-6f);
  EXPECT_NEAR(v[3], 0.6f / h, 1e-6f);                // right hand to the right
  EXPECT_NEAR(v[7], -0.8f / h, 1e-6f);               // left foot 0.8 m below the hip
  EXPECT_NEAR(v[13], 0.2f / h, 1e-6f);               // head above the neck
  EXPECT_NEAR(v[15], 1.6f / h, 1e-6f);               // hand-hand
  EXPECT_NEAR(v[16], 0.2f / h, 1e-6f);               // foot-foot
  EXPECT_NEAR(v[19], 0.0f, 1e-6f);                   // chest upright
  EXPECT_NEAR(v[21], std::numbers::pi_v<float> / 2, 1e-6f);  // forearm horizontal
  EXPECT_NEAR(v[23], std::numbers::pi_v<float>, 1e-6f);      // shin pointing down
}

TEST(Features, HandRaisedByKnownAngle) {
  auto v = features(repeat(tpose(30.0f), 10), Layout::paper);
  const float h = 1.55f;
  EXPECT_NEAR(v[0], -0.6f * std::cos(glm::radians(30.0f)) / h, 1e-6f);
  EXPECT_NEAR(v[1], 0.6f * std::sin(glm::radians(30.0f)) / h, 1e-6f);
  EXPECT_NEAR(v[21], glm::radians(60.0f), 1e-5f);  // 30 deg above horizontal = 60 deg from +y
}

TEST(Features, InvariantToHeadingPositionAndScale) {
  std::vector<BodyFrame> a;
  for (int i = 0; i < 40; ++i) {
    auto f = tpose(20.0f * std::sin(i * 0.3f));
    f.time_s = i / 30.0;
    f[J::right_hand].z += 0.1f * std::sin(i * 0.2f);
    a.push_back(f);
  }
  auto b = a;
  glm::quat yaw = glm::angleAxis(glm::radians(137.0f), glm::vec3(0, 1, 0));
  for (auto& f : b)
    for (auto& p : f.positions) p = yaw * (p * 1.3f) + glm::vec3(3.0f, 0.4f, -2.0f);
  auto fa = features(a), fb = features(b);
  for (std::size_t i = 0; i < fa.size(); ++i) EXPECT_NEAR(fa[i], fb[i], 1e-5f) << feature_table(Layout::motion)[i].name;
}

TEST(Features, Eq3NormalisedAndLiteral) {
  // left hand height 0.1 m above the shoulder in the first half, 0.3 m in the second half
  std::vector<BodyFrame> frames;
  for (int i = 0; i < 20; ++i) {
    auto f = tpose();
    f[J::left_hand].y += i < 10 ? 0.1f : 0.3f;
    f.time_s = i * 0.1;
    frames.push_back(f);
  }
  const float h = 1.55f;
  auto plain = features(frames, Layout::paper);
  EXPECT_NEAR(plain[1], 0.2f / h, 1e-6f);
  // distrust the second half: the normalised mean is the first half's value
  std::vector<TimeConfidence> tc = {{0.95, 10.0, 0.0f}};
  auto norm = features(frames, Layout::paper, tc);
  EXPECT_NEAR(norm[1], 0.1f / h, 1e-6f);
  // the paper's literal form subtracts (1 - w) times the interval's mean: 0.2 - 0.3
  auto literal = features(frames, Layout::paper, tc, true);
  EXPECT_NEAR(literal[1], -0.1f / h, 1e-6f);
  // half weight: (0.1 * 1 + 0.3 * 0.5) / 1.5
  auto half = features(frames, Layout::paper, {{0.95, 10.0, 0.5f}});
  EXPECT_NEAR(half[1], (0.1f + 0.15f) / 1.5f / h, 1e-6f);
}

TEST(Features, Eq4ConfidenceAndMissingJoints) {
  std::vector<BodyFrame> frames;
  for (int i = 0; i < 20; ++i) {
    auto f = tpose();
    f.time_s = i / 30.0;
    if (i % 2 == 1) f.confidence[std::size_t(J::left_hand)] = 0.0f, f[J::left_hand] = glm::vec3(NAN);
    if (i < 5) f.confidence[std::size_t(J::right_elbow)] = 0.5f;
    frames.push_back(f);
  }
  std::vector<float> conf;
  auto v = features(frames, Layout::paper, {}, false, &conf);
  EXPECT_NEAR(conf[0], 0.5f, 1e-6f);                      // lhand_pos: present in half the frames
  EXPECT_NEAR(v[0], -0.6f / 1.55f, 1e-6f);                // averaged over the frames that have it
  EXPECT_NEAR(conf[17], (5 * 0.5f + 15 * 1.0f) / 20, 1e-6f);  // elbow_elbow: min of both elbows
  auto ff = frame_features(frames, 1.55);
  auto jc = window_joint_confidence(ff, 0, frames.size());
  EXPECT_NEAR(jc[std::size_t(J::left_hand)], 0.5f, 1e-6f);
  EXPECT_NEAR(jc[std::size_t(J::head)], 1.0f, 1e-6f);
}

TEST(Features, MirrorSwapsSides) {
  auto frames = repeat(tpose(30.0f), 10);
  auto v = features(frames, Layout::paper);
  auto m = features(mirror_frames(frames), Layout::paper);
  EXPECT_NEAR(m[3], -v[0], 1e-6f);  // right hand x of the mirror = -(left hand x)
  EXPECT_NEAR(m[4], v[1], 1e-6f);
  EXPECT_NEAR(m[22], v[21], 1e-6f);
}

namespace {
std::vector<float> limb_features(const std::vector<BodyFrame>& frames) {
  auto scale = body_scale_estimate(frames).value();
  auto ff = frame_features(frames, scale, Normalise::limbs);
  std::size_t n = feature_table(Layout::limbs).size();
  std::vector<float> v(n), c(n);
  WindowOptions o;
  o.layout = Layout::limbs;
  window_features(v, c, ff, 0, frames.size(), o);
  return v;
}
// The same movement by a body with other proportions: legs (hips down) scaled about the hip centre.
std::vector<BodyFrame> longer_legs(std::vector<BodyFrame> frames, float k) {
  for (auto& f : frames) {
    for (J j : {J::left_knee, J::right_knee, J::left_foot, J::right_foot}) {
      J hip = (j == J::left_knee || j == J::left_foot) ? J::left_hip : J::right_hip;
      f[j] = f[hip] + (f[j] - f[hip]) * k;
    }
  }
  return frames;
}
}  // namespace

TEST(BodyScale, LimbLengthsFromTrackedJoints) {
  auto s = body_scale_estimate(repeat(tpose(), 5)).value();
  EXPECT_NEAR(s.height, 1.55, 1e-6);
  EXPECT_NEAR(s.arm[0], 0.6, 1e-6);
  EXPECT_NEAR(s.arm[1], 0.6, 1e-6);
  EXPECT_NEAR(s.leg[0], 0.8, 1e-6);
  EXPECT_NEAR(s.upper_arm[1], 0.3, 1e-6);
  EXPECT_NEAR(s.thigh[0], 0.4, 1e-6);
  EXPECT_NEAR(s.head, 0.2, 1e-6);
}

TEST(BodyScale, MissingTrunkAndFeetStillGiveASize) {
  auto frames = repeat(tpose(), 5);
  for (auto& f : frames)
    for (J j : {J::neck, J::torso, J::left_foot, J::right_foot}) f.confidence[std::size_t(j)] = 0.0f;
  auto s = body_scale_estimate(frames);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_NEAR(s->arm[0], 0.6, 1e-6);  // still measured
  // height from the arms by body proportions: 0.6 / 0.35
  EXPECT_NEAR(s->height, 0.6 / 0.35, 1e-6);
  EXPECT_NEAR(stream_body_height(frames).value(), 0.6 / 0.35, 1e-6);
  auto none = repeat(tpose(), 5);
  for (auto& f : none) f.confidence.fill(0.0f);
  EXPECT_FALSE(body_scale_estimate(none));
}

TEST(BodyScale, LowConfidencePositionsCountWhenNothingBetterIsSeen) {
  auto frames = repeat(tpose(), 6);
  for (auto& f : frames) f.confidence[std::size_t(J::neck)] = 0.05f;  // a barely trusted neck
  auto s = body_scale_estimate(frames).value();
  EXPECT_NEAR(s.head, 0.2, 1e-6);
  EXPECT_NEAR(s.height, 1.55, 1e-6);
}

TEST(FeatureLayout, LimbsLayoutDoesNotDependOnProportions) {
  // raise the left arm over 20 frames; the same movement with 1.3x longer legs
  std::vector<BodyFrame> frames;
  for (int i = 0; i < 20; ++i) {
    auto f = tpose(float(i) * 4.0f);
    f.time_s = i / 30.0;
    frames.push_back(f);
  }
  auto tall = longer_legs(frames, 1.3f);
  auto a = limb_features(frames), b = limb_features(tall);
  const auto& table = feature_table(Layout::limbs);
  ASSERT_EQ(a.size(), table.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    // foot-foot and knee-knee span the hips, whose width relative to the legs is a proportion of its own
    if (table[k].name.rfind("foot_foot", 0) == 0 || table[k].name.rfind("knee_knee", 0) == 0) continue;
    EXPECT_NEAR(a[k], b[k], 1e-4f) << table[k].name;
  }
  // the paper's height normalisation does change: the left hand over a taller body
  auto pa = features(frames, Layout::paper), pb = features(tall, Layout::paper);
  EXPECT_GT(std::abs(pa[0] - pb[0]), 0.02f);
  // and a child (the whole body at 0.7x) gives the same limbs features too
  auto child = frames;
  for (auto& f : child)
    for (auto& p : f.positions) p *= 0.7f;
  auto c = limb_features(child);
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(a[k], c[k], 1e-4f) << table[k].name;
}

TEST(FeatureLayout, LimbsHandOverArmLength) {
  auto v = limb_features(repeat(tpose(), 10));
  // left hand 0.6 m to the performer's left: -1 arm length; right hand +1
  EXPECT_NEAR(v[0], -1.0f, 1e-6f);
  EXPECT_NEAR(v[3], 1.0f, 1e-6f);
  EXPECT_NEAR(v[7], -1.0f, 1e-6f);   // foot one leg length below the hip
  EXPECT_NEAR(v[13], 1.0f, 1e-6f);   // head one neck-head length above the neck
  EXPECT_NEAR(v[15], 1.6f / 1.2f, 1e-6f);  // hand-hand over both arms
  EXPECT_NEAR(v[25], -1.0f, 1e-6f);  // left elbow one upper arm to the left of the shoulder
  EXPECT_NEAR(v[32], -1.0f, 1e-6f);  // left knee one thigh below the hip
}
