#include <engine/anim/body_map.hpp>
#include <engine/anim/kinect_sim.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace engine::anim;

namespace {
// A small humanoid in a T-pose, facing +z (its left is +x), metres.
Skeleton humanoid(const std::string& prefix = "") {
  SkeletonDesc d;
  d.names = {"Hips", "Spine", "Chest", "Neck", "Head", "LeftArm", "LeftForeArm", "LeftHand", "RightArm", "RightForeArm",
             "RightHand", "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg", "RightFoot"};
  for (auto& n : d.names) n = prefix + n;
  d.parents = {-1, 0, 1, 2, 3, 2, 5, 6, 2, 8, 9, 0, 11, 12, 0, 14, 15};
  d.offsets = {{0, 0.95f, 0},   {0, 0.10f, 0},  {0, 0.15f, 0},   {0, 0.2f, 0},    {0, 0.1f, 0},    {0.18f, 0.15f, 0},
               {0.28f, 0, 0},   {0.25f, 0, 0},  {-0.18f, 0.15f, 0}, {-0.28f, 0, 0}, {-0.25f, 0, 0}, {0.09f, -0.05f, 0},
               {0, -0.42f, 0},  {0, -0.42f, 0}, {-0.09f, -0.05f, 0}, {0, -0.42f, 0}, {0, -0.42f, 0}};
  return Skeleton::create(d).value();
}
}  // namespace

TEST(BodyMap, AutomaticForMixamoStyleNames) {
  for (std::string prefix : {"", "mixamorig:"}) {
    auto s = humanoid(prefix);
    auto m = body_map_auto(s);
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_EQ(s.name(std::size_t(m->sources[std::size_t(BodyJoint::left_shoulder)].joint)), prefix + "LeftArm");
    EXPECT_EQ(s.name(std::size_t(m->sources[std::size_t(BodyJoint::right_foot)].joint)), prefix + "RightFoot");
    // torso: the spine joint nearest the middle of hips and neck (hip joints at 0.90, neck at 1.40: middle 1.15; Spine 1.05, Chest 1.20)
    EXPECT_EQ(s.name(std::size_t(m->sources[std::size_t(BodyJoint::torso)].joint)), prefix + "Chest");
  }
}

TEST(BodyMap, ErrorNamesUnmappedJoints) {
  SkeletonDesc d;
  d.names = {"root", "thing"};
  d.parents = {-1, 0};
  d.offsets = {{0, 0, 0}, {0, 1, 0}};
  auto s = Skeleton::create(d).value();
  auto m = body_map_auto(s);
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("left_hand"), std::string::npos);
  EXPECT_NE(m.error().message.find("head"), std::string::npos);
}

TEST(BodyMap, MapFileOverridesAndReportsLine) {
  auto s = humanoid();
  auto base = body_map_auto(s).value();
  auto m = body_map_parse("# my rig\nleft_hand = LeftForeArm 0.1 0 0\n", "rig.map", s, &base);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->sources[std::size_t(BodyJoint::left_hand)].joint, s.find("LeftForeArm"));
  EXPECT_FLOAT_EQ(m->sources[std::size_t(BodyJoint::left_hand)].local_offset.x, 0.1f);
  auto bad = body_map_parse("\nleft_hand = NoSuchJoint\n", "rig.map", s, &base);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("rig.map:2"), std::string::npos);
  EXPECT_FALSE(body_map_parse("elbow = LeftArm\n", "rig.map", s, &base));
}

TEST(BodyMap, StandingHeightOfHandBuiltRig) {
  auto s = humanoid();
  auto m = body_map_auto(s).value();
  // head 0.1 above neck, neck 0.5 above hips, legs 0.84 from hip joint (which sits 0.05 below hips)
  double h = body_standing_height(s, m);
  EXPECT_NEAR(h, 0.1 + (0.10 + 0.15 + 0.2 + 0.05) + 0.84, 0.02);
}

TEST(BodyMap, ClipToStreamLeftIsLeft) {
  Clip c;
  c.skeleton = humanoid();
  c.fps = 30;
  c.resize(2);
  auto stream = clip_to_body_stream(c, body_map_auto(c.skeleton).value());
  ASSERT_EQ(stream.frames.size(), 2u);
  const auto& f = stream.frames[0];
  EXPECT_GT(f[BodyJoint::left_hand].x, f[BodyJoint::right_hand].x);  // facing +z: the left is +x
  EXPECT_NEAR(f[BodyJoint::left_hand].x, 0.18f + 0.28f + 0.25f, 1e-5f);
  EXPECT_FLOAT_EQ(f.conf(BodyJoint::head), 1.0f);
}

namespace {
Clip walking_clip() {
  Clip c;
  c.name = "walkish";
  c.skeleton = humanoid();
  c.fps = 60;
  c.resize(241);
  for (std::size_t f = 0; f < c.frames(); ++f) {
    float t = float(f) / 60.0f;
    c.local_rotations(f, 11) = glm::angleAxis(0.4f * std::sin(6.0f * t), glm::vec3(1, 0, 0));
    c.local_rotations(f, 14) = glm::angleAxis(-0.4f * std::sin(6.0f * t), glm::vec3(1, 0, 0));
    c.local_rotations(f, 5) = glm::angleAxis(-1.3f, glm::vec3(0, 0, 1));
    c.local_rotations(f, 8) = glm::angleAxis(1.3f, glm::vec3(0, 0, 1));
    c.local_positions(f, 0) = {0, 0.95f, 0.8f * t};
  }
  return c;
}
}  // namespace

TEST(KinectSim, DeterministicForSeedAndDifferentAcrossSeeds) {
  Clip c = walking_clip();
  auto m = body_map_auto(c.skeleton).value();
  KinectSimOptions o;
  o.seed = 7;
  auto a = kinect_simulate(c, m, o), b = kinect_simulate(c, m, o);
  o.seed = 8;
  auto d = kinect_simulate(c, m, o);
  ASSERT_EQ(a.frames.size(), 121u);  // 4 s at 30 Hz
  bool same = true, differ = false;
  for (std::size_t f = 0; f < a.frames.size(); ++f)
    for (std::size_t j = 0; j < kBodyJoints; ++j) {
      const auto &pa = a.frames[f].positions[j], &pb = b.frames[f].positions[j], &pd = d.frames[f].positions[j];
      if (a.frames[f].confidence[j] > 0) same = same && pa == pb;
      if (a.frames[f].confidence[j] > 0 && d.frames[f].confidence[j] > 0) differ = differ || pa != pd;
    }
  EXPECT_TRUE(same);
  EXPECT_TRUE(differ);
}

TEST(KinectSim, SensorSpaceNoiseAndConfidence) {
  Clip c = walking_clip();
  auto m = body_map_auto(c.skeleton).value();
  KinectSimOptions o;
  o.dropout_rate_hz = 0.0;
  auto s = kinect_simulate(c, m, o);
  // facing the sensor 3 m away: z about 2.6, the subject's left at smaller x... no: x toward
  // the subject's right, so the left hand has the smaller x
  const auto& f0 = s.frames[0];
  EXPECT_NEAR(f0[BodyJoint::torso].z, 3.0f, 0.15f);
  EXPECT_LT(f0[BodyJoint::left_hand].x, f0[BodyJoint::right_hand].x);
  // noise: torso error against the clean clip, about 2 cm
  auto clean = clip_to_body_stream(clip_resample(c, 30.0), m);
  double sum = 0;
  int n = 0;
  for (std::size_t f = 1; f < s.frames.size(); ++f) {
    // frame-to-frame differences of the noisy minus clean torso height (y is not affected by placement)
    double e = s.frames[f][BodyJoint::torso].y - (clean.frames[f][BodyJoint::torso].y - 0.9);
    sum += e * e;
    ++n;
  }
  double rms = std::sqrt(sum / n);
  EXPECT_GT(rms, 0.008);
  EXPECT_LT(rms, 0.04);
  for (const auto& f : s.frames)
    for (float cf : f.confidence) EXPECT_TRUE(cf == 0.0f || cf == 0.5f || cf == 1.0f);
}

TEST(KinectSim, PitchTurnsTheSensorAboutItsOwnXAxis) {
  // the same performer seen by a level sensor and by one tilted 20 degrees down from the same
  // place: every joint's sensor coordinates turn about the sensor's x axis by the tilt
  Clip c = walking_clip();
  auto m = body_map_auto(c.skeleton).value();
  KinectSimOptions o;
  o.dropout_rate_hz = 0.0;
  o.noise_m = 0.0;
  auto level = kinect_simulate(c, m, o);
  o.pitch_deg = 20.0;
  auto tilted = kinect_simulate(c, m, o);
  ASSERT_EQ(level.frames.size(), tilted.frames.size());
  const float cs = std::cos(20.0f * 3.14159265f / 180.0f), sn = std::sin(20.0f * 3.14159265f / 180.0f);
  std::size_t compared = 0, joints = 0;
  for (std::size_t f = 0; f < level.frames.size(); f += 10)
    for (std::size_t j = 0; j < kBodyJoints; ++j, ++joints) {
      // tilted from the same height, a joint can leave one sensor's view (the head looking down)
      if (!(level.frames[f].confidence[j] > 0) || !(tilted.frames[f].confidence[j] > 0)) continue;
      ++compared;
      const auto& a = level.frames[f].positions[j];
      const auto& b = tilted.frames[f].positions[j];
      EXPECT_NEAR(b.x, a.x, 1e-4f);
      EXPECT_NEAR(b.y, cs * a.y + sn * a.z, 1e-4f);
      EXPECT_NEAR(b.z, cs * a.z - sn * a.y, 1e-4f);
    }
  EXPECT_GT(compared, joints / 2);
  // looking down from where it aims at the torso, the body's up leans towards the sensor: the
  // head nearer than the feet
  o.sensor_height_m = 0.9 + 3.0 * std::tan(20.0 * 3.14159265 / 180.0);
  tilted = kinect_simulate(c, m, o);
  const auto& f0 = tilted.frames[0];
  ASSERT_GT(f0.conf(BodyJoint::head), 0.0f);
  ASSERT_GT(f0.conf(BodyJoint::left_foot), 0.0f);
  const float head_z = f0[BodyJoint::head].z, feet_z = 0.5f * (f0[BodyJoint::left_foot].z + f0[BodyJoint::right_foot].z);
  EXPECT_LT(head_z, feet_z - 0.4f);
}

TEST(KinectSim, SideViewOccludesFarArm) {
  Clip c = walking_clip();
  auto m = body_map_auto(c.skeleton).value();
  KinectSimOptions o;
  o.dropout_rate_hz = 0.0;
  o.yaw_deg = 90.0;  // sensor on the performer's left: the right arm is behind the torso
  auto s = kinect_simulate(c, m, o);
  int right_inferred = 0, left_inferred = 0;
  for (const auto& f : s.frames) {
    right_inferred += f.conf(BodyJoint::right_elbow) == 0.5f;
    left_inferred += f.conf(BodyJoint::left_elbow) == 0.5f;
  }
  EXPECT_GT(right_inferred, int(s.frames.size()) / 2);
  EXPECT_EQ(left_inferred, 0);
}

TEST(KinectSim, DropoutsMarkJointsMissing) {
  Clip c = walking_clip();
  auto m = body_map_auto(c.skeleton).value();
  KinectSimOptions o;
  o.dropout_rate_hz = 2.0;
  auto s = kinect_simulate(c, m, o);
  int missing = 0;
  for (const auto& f : s.frames)
    for (std::size_t j = 0; j < kBodyJoints; ++j)
      if (f.confidence[j] == 0.0f) {
        ++missing;
        EXPECT_TRUE(std::isnan(f.positions[j].x));
      }
  EXPECT_GT(missing, 50);
}
