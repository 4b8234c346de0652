// Depth shots drawn on lavapipe (label gpu): the depth and parts of a character against geometry
// computed here, and the shipped body tracker on a held-out performer and body size.

#include <engine/anim/retarget.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/bodytrack/tracker.hpp>
#include <engine/core/fs.hpp>
#include <engine/scene/depth_render.hpp>

#include <test_support.hpp>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <optional>

using namespace engine;

#ifdef ENGINE_SANITIZER_BUILD
// lavapipe's unloaded driver module reads as a leak (as in render_test.cpp); other errors still fail
extern "C" const char* __asan_default_options() { return "detect_leaks=0"; }
#endif

namespace {

render::RendererDesc validated() {
  render::RendererDesc d;
  d.validation = true;
  return d;
}

scene::CharacterRig default_rig() {
  auto rig = scene::rig_load(test::source_dir() / "assets/characters/humanoid.glb");
  EXPECT_TRUE(rig) << rig.error().to_string();
  return std::move(*rig);
}

}  // namespace

TEST(DepthRender, DepthPartsAndJointsMatchTheSensorsGeometry) {
  auto k = bodytrack::DepthIntrinsics::kinect_v1(320, 240);
  auto dr = scene::DepthRenderer::create(k, validated());
  ASSERT_TRUE(dr) << dr.error().to_string();
  auto rig = default_rig();
  auto model = (*dr)->add_rig(rig);
  ASSERT_TRUE(model);
  scene::Drawable d;  // the rest pose at the origin
  scene::SensorPlacement p;
  p.eye = {0.0f, 1.0f, 3.0f};
  p.target = {0.0f, 1.0f, 0.0f};
  auto shot = (*dr)->render(*model, rig, d, p);
  ASSERT_TRUE(shot) << shot.error().to_string();

  // joints: the sensor looks down -z from (0, 1, 3), so a world point (x, y, z) is at
  // (-x, y - 1, 3 - z) in body space (x to the sensor's left, right-handed)
  auto world = scene::drawable_body(rig, d);
  for (std::size_t j = 0; j < anim::kBodyJoints; ++j) {
    glm::vec3 expected(-world[j].x, world[j].y - 1.0f, 3.0f - world[j].z);
    EXPECT_NEAR(glm::length(shot->joints[j] - expected), 0.0f, 1e-4f) << anim::body_joint_name(j);
  }
  // the character faces +z, towards the sensor: its left hand is at -x, as NiTE and the Kinect
  // simulator put it
  EXPECT_LT(shot->joints[std::size_t(anim::BodyJoint::left_hand)].x, shot->joints[std::size_t(anim::BodyJoint::right_hand)].x);

  std::size_t hits = 0;
  for (std::size_t i = 0; i < shot->depth.mm.size(); ++i) {
    EXPECT_EQ(shot->depth.mm[i] != 0, shot->parts[i] != 255) << "pixel " << i;
    if (shot->depth.mm[i] == 0) continue;
    ++hits;
    EXPECT_LT(shot->parts[i], 15);
  }
  EXPECT_GT(hits, 1500u);
  // at the pixel each of these joints projects to, the surface lies in front of the joint by less
  // than a body's half depth, and belongs to that joint's part or a neighbour's
  for (auto j : {anim::BodyJoint::head, anim::BodyJoint::torso, anim::BodyJoint::left_knee, anim::BodyJoint::right_knee}) {
    glm::vec3 c = shot->joints[std::size_t(j)];
    glm::vec2 px = bodytrack::camera_to_depth(k, bodytrack::image_from_body(c));
    std::size_t i = std::size_t(std::lround(px.y)) * std::size_t(k.width) + std::size_t(std::lround(px.x));
    ASSERT_NE(shot->depth.mm[i], 0) << anim::body_joint_name(j);
    float z = float(shot->depth.mm[i]) * 0.001f;
    EXPECT_LT(z, c.z + 0.01f) << anim::body_joint_name(j);
    EXPECT_GT(z, c.z - 0.2f) << anim::body_joint_name(j);
    EXPECT_EQ(shot->parts[i], std::uint8_t(j)) << anim::body_joint_name(j);
  }
  EXPECT_EQ((*dr)->intrinsics().width, 320);
}

// The shipped tracker, a depth renderer at Kinect v1's QVGA and the default character on it.
class TrackerScene : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto model_path = test::source_dir() / "assets/bodytrack/body_parts.forest";
    if (!std::filesystem::exists(model_path)) GTEST_SKIP() << "no shipped tracker model at " << model_path;
    auto t = bodytrack::BodyTracker::load(model_path);
    ASSERT_TRUE(t) << t.error().to_string();
    tracker.emplace(std::move(*t));
    auto r = scene::DepthRenderer::create(k, validated());
    ASSERT_TRUE(r) << r.error().to_string();
    dr = std::move(*r);
    rig = default_rig();
    auto m = dr->add_rig(rig);
    ASSERT_TRUE(m);
    model = *m;
  }
  // Frame f of a clip by the default character at `scale`, drawn facing the sensor 2.5 m away
  // with the sensor at height eye_y.
  core::Result<scene::DepthShot> facing_shot(const anim::Clip& clip, std::size_t f, float scale, float eye_y) {
    scene::Drawable d;
    d.posed = true;
    d.pose = clip.pose(f);
    d.transform = glm::scale(glm::mat4(1.0f), glm::vec3(scale));
    auto world = scene::drawable_body(rig, d);
    glm::vec3 torso = world[std::size_t(anim::BodyJoint::torso)];
    float h = anim::body_heading(world);
    scene::SensorPlacement p{torso + glm::vec3(2.5f * std::sin(h), 0.0f, 2.5f * std::cos(h)), torso};
    p.eye.y = eye_y;
    auto shot = dr->render(model, rig, d, p);
    if (shot) shot->depth.time_s = double(f) / clip.fps;
    return shot;
  }
  bodytrack::DepthIntrinsics k = bodytrack::DepthIntrinsics::kinect_v1(320, 240);
  std::optional<bodytrack::BodyTracker> tracker;
  std::unique_ptr<scene::DepthRenderer> dr;
  scene::CharacterRig rig;
  render::ModelHandle model;
};

TEST_F(TrackerScene, TracksAHeldOutPerformerAtAHeldOutSize) {
  // performer 4 of the embedded library is never used in training; 0.75x is not a training size
  std::size_t frames = 0, within = 0, shoulders_right = 0;
  double err = 0;
  for (const char* name : {"p4_wave.bvh", "p4_walk.bvh", "p4_kick.bvh"}) {
    auto clips = assets::motion_load(test::source_dir() / "assets/motion/clips" / name);
    ASSERT_TRUE(clips) << clips.error().to_string();
    auto clip = scene::rig_clip(rig, name, [&]() -> core::Result<anim::Clip> { return clips->front(); });
    ASSERT_TRUE(clip);
    tracker->reset();
    for (std::size_t f = 0; f < (*clip)->frames(); f += 2) {
      scene::Drawable d;
      d.posed = true;
      d.pose = (*clip)->pose(f);
      d.transform = glm::scale(glm::mat4(1.0f), glm::vec3(0.75f));
      auto world = scene::drawable_body(rig, d);
      glm::vec3 torso = world[std::size_t(anim::BodyJoint::torso)];
      scene::SensorPlacement p;
      // facing the sensor 2.4 m away at 0.9 m, as a Kinect stands in front of a player
      p.eye = glm::vec3(torso.x, 0.9f, torso.z + 2.4f);
      p.target = glm::vec3(torso.x, torso.y, torso.z);
      auto shot = dr->render(model, rig, d, p);
      ASSERT_TRUE(shot);
      shot->depth.time_s = double(f) / (*clip)->fps;
      bodytrack::depth_sensor_artifacts(shot->depth, f);
      auto body = tracker->track(shot->depth);
      ASSERT_TRUE(body) << body.error().to_string();
      ASSERT_TRUE(body->has_value()) << name << " frame " << f << ": nobody found";
      for (std::size_t j = 0; j < anim::kBodyJoints; ++j) {
        double e = glm::length((**body).positions[j] - shot->joints[j]);
        err += e;
        within += e < 0.10 ? 1 : 0;
        EXPECT_GE((**body).confidence[j], 0.0f);
        EXPECT_LE((**body).confidence[j], 1.0f);
      }
      shoulders_right += (**body)[anim::BodyJoint::left_shoulder].x < (**body)[anim::BodyJoint::right_shoulder].x ? 1 : 0;
      ++frames;
    }
  }
  ASSERT_GT(frames, 30u);
  const double share = double(within) / double(frames * anim::kBodyJoints), mean_cm = 100.0 * err / double(frames * anim::kBodyJoints);
  std::printf("tracked %zu frames: %.2f of joints within 10 cm, mean error %.1f cm\n", frames, share, mean_cm);
  // measured 0.98 and 3.6 cm with the shipped model (docs/BODYTRACK.md)
  EXPECT_GT(share, 0.85);
  EXPECT_LT(mean_cm, 8.0);
  // the subject's left shoulder at -x, as NiTE and the simulator report it
  EXPECT_GT(double(shoulders_right) / double(frames), 0.9);
  EXPECT_EQ(dr->intrinsics().height, 240);
}

TEST_F(TrackerScene, JointsTheBodyHidesGetLowerConfidence) {
  auto clips = assets::motion_load(test::source_dir() / "assets/motion/clips/p4_walk.bvh");
  ASSERT_TRUE(clips);
  auto clip = scene::rig_clip(rig, "walk", [&]() -> core::Result<anim::Clip> { return clips->front(); });
  ASSERT_TRUE(clip);
  // facing the sensor, the right forearm and hand hidden (their pixels removed, as if behind
  // something): their confidence must fall well below the left's
  double near_conf = 0, far_conf = 0;
  int frames = 0;
  for (std::size_t f = 0; f < (*clip)->frames(); f += 3) {
    auto shot = facing_shot(**clip, f, 1.0f, 1.0f);
    ASSERT_TRUE(shot);
    for (std::size_t i = 0; i < shot->parts.size(); ++i)
      if (shot->parts[i] == std::uint8_t(anim::BodyJoint::right_hand) || shot->parts[i] == std::uint8_t(anim::BodyJoint::right_elbow))
        shot->depth.mm[i] = 0;
    auto body = tracker->track(shot->depth);
    ASSERT_TRUE(body && body->has_value());
    using J = anim::BodyJoint;
    near_conf += (**body).conf(J::left_hand) + (**body).conf(J::left_elbow);
    far_conf += (**body).conf(J::right_hand) + (**body).conf(J::right_elbow);
    ++frames;
  }
  ASSERT_GT(frames, 10);
  std::printf("seen arm's confidence %.2f, hidden arm's %.2f\n", near_conf / (2 * frames), far_conf / (2 * frames));
  EXPECT_LT(far_conf, 0.5 * near_conf);
}

TEST_F(TrackerScene, AChildsWellSeenJointsAreTrustedAsAnAdultsAre) {
  // the same crouch, facing the sensor 2.5 m away, by the default character at 0.6x (a child of
  // about 1 m, smaller than any training body) and at 1.0x: a part's mass is its area in m^2, so
  // against the training bodies' typical mass alone the crouching child's joints count for less
  // (measured: adult 0.78, child 0.84, child against the typical size alone 0.80)
  auto clips = assets::motion_load(test::source_dir() / "assets/motion/clips/p4_crouch.bvh");
  ASSERT_TRUE(clips);
  auto clip = scene::rig_clip(rig, "crouch", [&]() -> core::Result<anim::Clip> { return clips->front(); });
  ASSERT_TRUE(clip);
  auto mean_confidence = [&](float scale, bool relative) {
    bodytrack::TrackerOptions o;
    o.size_relative_confidence = relative;
    auto t = bodytrack::BodyTracker::load(test::source_dir() / "assets/bodytrack/body_parts.forest", o);
    EXPECT_TRUE(t);
    double sum = 0;
    int n = 0;
    for (std::size_t f = 0; f < (*clip)->frames(); f += 4) {
      auto shot = facing_shot(**clip, f, scale, 0.8f);
      EXPECT_TRUE(shot);
      if (!shot) continue;
      auto body = t->track(shot->depth);
      if (!body || !body->has_value()) continue;
      for (float c : (**body).confidence) sum += c;
      n += int(anim::kBodyJoints);
    }
    EXPECT_GT(n, 10 * int(anim::kBodyJoints)) << "scale " << scale;
    return n > 0 ? sum / n : 0.0;
  };
  const double adult = mean_confidence(1.0f, true), child = mean_confidence(0.6f, true),
               child_absolute = mean_confidence(0.6f, false);
  std::printf("mean joint confidence: adult %.2f, child %.2f (against the typical size alone %.2f)\n", adult, child, child_absolute);
  EXPECT_GT(child, 0.9 * adult);
  EXPECT_LT(child_absolute, child);
}

TEST_F(TrackerScene, AStillPersonSizedShapeIsNotTakenForAPersonUntilItMoves) {
  // A person standing perfectly still in the first pose of a wave for 1 s (only the sensor's
  // noise changes between frames), then waving, then still again in the last pose for 1 s; an
  // adult and a child of about 1.1 m (whose arm is a few pixels wide). With user detection (as the
  // engine's sensor sources track), nobody is found while the shape stands still, the waving
  // person is found and then followed through the still second after; without it, every frame
  // has a body (so the still shape is a person-sized, trackable one).
  auto clips = assets::motion_load(test::source_dir() / "assets/motion/clips/p4_wave.bvh");
  ASSERT_TRUE(clips);
  auto clip = scene::rig_clip(rig, "wave", [&]() -> core::Result<anim::Clip> { return clips->front(); });
  ASSERT_TRUE(clip);
  const std::size_t n = (*clip)->frames();
  ASSERT_GT(n, 60u);
  const double fps = (*clip)->fps;
  const auto model_path = test::source_dir() / "assets/bodytrack/body_parts.forest";
  for (float scale : {1.0f, 0.6f}) {
    SCOPED_TRACE("scale " + std::to_string(scale));
    bodytrack::TrackerOptions o;
    o.detect_by_motion = true;
    auto detecting = bodytrack::BodyTracker::load(model_path, o);
    ASSERT_TRUE(detecting);
    auto every_frame = bodytrack::BodyTracker::load(model_path);
    ASSERT_TRUE(every_frame);
    const std::size_t still = std::size_t(fps);  // 1 s
    int found_still_before = 0, found_alone_before = 0, found_moving = 0, moving = 0, found_still_after = 0, still_frames = 0;
    for (std::size_t i = 0; i < still + n + still; i += 2) {
      const std::size_t f = i < still ? 0 : i < still + n ? i - still : n - 1;
      auto shot = facing_shot(**clip, f, scale, 0.9f);
      ASSERT_TRUE(shot);
      shot->depth.time_s = double(i) / fps;
      bodytrack::depth_sensor_artifacts(shot->depth, 1000 + i);
      auto a = detecting->track(shot->depth);
      auto b = every_frame->track(shot->depth);
      ASSERT_TRUE(a && b);
      if (i < still) {
        found_still_before += a->has_value() ? 1 : 0;
        found_alone_before += b->has_value() ? 1 : 0;
        ++still_frames;
      } else if (i < still + n) {
        found_moving += a->has_value() ? 1 : 0;
        ++moving;
      } else {
        found_still_after += a->has_value() ? 1 : 0;
      }
    }
    std::printf("scale %.1f: bodies still before %d of %d (without detection %d), waving %d of %d, still after %d of %d\n", scale,
                found_still_before, still_frames, found_alone_before, found_moving, moving, found_still_after, still_frames);
    EXPECT_EQ(found_still_before, 0);
    EXPECT_EQ(found_alone_before, still_frames);
    EXPECT_GT(found_moving, moving * 8 / 10);
    EXPECT_EQ(found_still_after, still_frames);
  }
}
