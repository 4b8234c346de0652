#include <engine/anim/blend.hpp>
#include <engine/anim/retarget.hpp>

#include "test_support.hpp"

#include <engine/assets/bvh.hpp>
#include <engine/assets/motion_import.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace engine::anim;

namespace {
Skeleton arm() {
  SkeletonDesc d;
  d.names = {"root", "upper", "lower"};
  d.parents = {-1, 0, 1};
  d.offsets = {{0, 1, 0}, {0.3f, 0, 0}, {0.3f, 0, 0}};
  return Skeleton::create(d).value();
}
Pose arm_pose(float a, float b) {
  Pose p = Pose::rest(arm());
  p.local_rotations[1] = glm::angleAxis(a, glm::vec3(0, 0, 1));
  p.local_rotations[2] = glm::angleAxis(b, glm::vec3(0, 0, 1));
  return p;
}
float max_angle_deg(const Pose& a, const Pose& b) {
  float worst = 0;
  for (std::size_t j = 0; j < a.size(); ++j) {
    float d = std::min(1.0f, std::abs(glm::dot(a.local_rotations[j], b.local_rotations[j])));
    worst = std::max(worst, glm::degrees(2.0f * std::acos(d)));
  }
  return worst;
}
}  // namespace

TEST(Inertialize, NoJumpAtTransitionAndConvergesWithinFiveHalfLives) {
  // source: joint turning at 1 rad/s; destination: 90 degrees away, turning the other way
  const float dt = 1.0f / 60.0f, halflife = 0.1f;
  auto src = [&](float t) { return arm_pose(1.0f * t, 0.2f); };
  auto dst = [&](float t) { return arm_pose(1.6f - 0.5f * t, -0.4f); };
  float t0 = 1.0f;
  InertializeState s;
  inertialize_transition(s, src(t0), src(t0 - dt), dst(0.0f), dst(-dt), dt);
  Pose prev = src(t0);
  float worst_step = 0;
  Pose out;
  int frames = int(std::ceil(5 * halflife / dt));
  for (int k = 1; k <= frames; ++k) {
    out = inertialize_update(s, dst(float(k) * dt), halflife, dt);
    worst_step = std::max(worst_step, max_angle_deg(prev, out) / dt);  // degrees per second
    prev = out;
  }
  // a hard switch would jump ~80 degrees in one frame (4800 deg/s); inertialization stays near the
  // clips' own speeds plus the decaying offset
  EXPECT_LT(worst_step, 1000.0f);
  EXPECT_LT(max_angle_deg(out, dst(float(frames) * dt)), 1.0f);  // converged below 1 degree
}

TEST(Inertialize, FirstFrameContinuesTheSourcePose) {
  InertializeState s;
  const float dt = 1.0f / 30.0f;
  inertialize_transition(s, arm_pose(0.5f, 0.5f), arm_pose(0.5f, 0.5f), arm_pose(-1.0f, 0.0f), arm_pose(-1.0f, 0.0f), dt);
  Pose out = inertialize_update(s, arm_pose(-1.0f, 0.0f), 0.2f, 0.0f);
  EXPECT_LT(max_angle_deg(out, arm_pose(0.5f, 0.5f)), 0.01f);
}

TEST(Crossfade, SmoothstepWeights) {
  EXPECT_FLOAT_EQ(crossfade_weight(0.0f, 0.5f), 0.0f);
  EXPECT_FLOAT_EQ(crossfade_weight(0.25f, 0.5f), 0.5f);
  EXPECT_FLOAT_EQ(crossfade_weight(1.0f, 0.5f), 1.0f);
}

TEST(ScaledAxis, RoundTrip) {
  glm::quat q = glm::angleAxis(2.5f, glm::normalize(glm::vec3(1, 2, -0.5f)));
  glm::quat r = quat_from_scaled_axis(quat_to_scaled_axis(q));
  EXPECT_GT(std::abs(glm::dot(q, r)), 1.0f - 1e-6f);
}

namespace {
std::filesystem::path clip_path(const std::string& name) { return engine::test::source_dir() / "assets" / "motion" / "clips" / name; }
}  // namespace

TEST(Retarget, BoneDirectionsFollowTheSourceOnAnotherRig) {
  // source performer 4 (1.93 m) onto performer 1's skeleton (1.62 m): different proportions
  auto src = engine::assets::bvh_load(clip_path("p4_kick.bvh")).value();
  auto tgt = engine::assets::bvh_load(clip_path("p1_walk.bvh")).value();
  auto rt = retarget_prepare(tgt.skeleton).value();
  RetargetOptions o;
  o.origin = glm::vec3(2.0f, 0.0f, -1.0f);
  o.heading_rad = 1.0f;
  o.pin_feet = false;  // direction matching alone (pinned feet bend the legs a little: FootPinning)
  auto out = retarget_clip(rt, src, o).value();
  ASSERT_EQ(out.frames(), src.frames());
  auto sm = body_map_auto(src.skeleton).value();
  auto stream_src = clip_to_body_stream(src, sm);
  auto stream_out = clip_to_body_stream(out, rt.target_map);
  float yaw = o.heading_rad - body_heading(stream_src.frames[0].positions);
  glm::quat align = glm::angleAxis(yaw, glm::vec3(0, 1, 0));
  float worst = 0;
  for (std::size_t f = 0; f < out.frames(); f += 5) {
    for (auto [a, b] : {std::pair{BodyJoint::left_elbow, BodyJoint::left_hand}, std::pair{BodyJoint::right_knee, BodyJoint::right_foot},
                        std::pair{BodyJoint::right_hip, BodyJoint::right_knee}, std::pair{BodyJoint::torso, BodyJoint::neck}}) {
      glm::vec3 ds = align * glm::normalize(stream_src.frames[f][b] - stream_src.frames[f][a]);
      glm::vec3 dt = glm::normalize(stream_out.frames[f][b] - stream_out.frames[f][a]);
      worst = std::max(worst, glm::degrees(std::acos(std::clamp(glm::dot(ds, dt), -1.0f, 1.0f))));
    }
  }
  EXPECT_LT(worst, 3.0f);
  // starts where the character stands, facing where it faces: no teleport, no spin
  const auto& b0 = stream_out.frames[0];
  glm::vec3 hip = 0.5f * (b0[BodyJoint::left_hip] + b0[BodyJoint::right_hip]);
  EXPECT_NEAR(hip.x, o.origin.x, 0.02f);
  EXPECT_NEAR(hip.z, o.origin.z, 0.02f);
  EXPECT_NEAR(body_heading(b0.positions), o.heading_rad, 0.05f);
}

TEST(Retarget, RootMotionScaledByLegLength) {
  auto src = engine::assets::bvh_load(clip_path("p4_walk.bvh")).value();  // tall performer walking
  auto tgt = engine::assets::bvh_load(clip_path("p1_walk.bvh")).value();  // short one's skeleton
  auto rt = retarget_prepare(tgt.skeleton).value();
  auto out = retarget_clip(rt, src, {}).value();
  auto leg = [](const BodyStream& s) {
    const auto& b = s.frames[0];
    return glm::length(b[BodyJoint::left_knee] - b[BodyJoint::left_hip]) + glm::length(b[BodyJoint::left_foot] - b[BodyJoint::left_knee]);
  };
  auto travel = [](const BodyStream& s) {
    auto hip = [](const BodyFrame& b) { return 0.5f * (b[BodyJoint::left_hip] + b[BodyJoint::right_hip]); };
    glm::vec3 d = hip(s.frames.back()) - hip(s.frames.front());
    return std::sqrt(d.x * d.x + d.z * d.z);
  };
  auto s_src = clip_to_body_stream(src, body_map_auto(src.skeleton).value());
  auto s_out = clip_to_body_stream(out, rt.target_map);
  ASSERT_GT(travel(s_src), 1.0f);
  EXPECT_NEAR(travel(s_out) / travel(s_src), leg(s_out) / leg(s_src), 0.03f);
}

TEST(FootPinning, ContactsOfAKnownTrajectory) {
  // 30 fps: planted for 10 frames, a 0.5 s swing 20 cm up and 40 cm on, planted 12 frames
  std::vector<glm::vec3> foot;
  for (int i = 0; i < 10; ++i) foot.emplace_back(0.0f, 0.05f, 0.0f);
  for (int i = 1; i <= 15; ++i) {
    const float t = float(i) / 15.0f;
    foot.emplace_back(0.0f, 0.05f + 0.2f * std::sin(t * 3.14159f), 0.4f * t);
  }
  for (int i = 0; i < 12; ++i) foot.emplace_back(0.0f, 0.05f, 0.4f);
  const auto phases = foot_contacts(foot, 30.0);
  ASSERT_EQ(phases.size(), 2u);
  EXPECT_LE(phases[0].begin, 0u);
  EXPECT_GE(phases[0].end, 9u);
  EXPECT_LE(phases[0].end, 12u);
  EXPECT_GE(phases[1].begin, 23u);
  EXPECT_EQ(phases[1].end, foot.size());
  EXPECT_LT(foot_slide_cm(foot, phases), 1.5);  // planted (at most a swing frame at a phase's edge)
  // a foot dragged 1 cm a frame along the floor through one phase: 9 cm over 10 frames
  std::vector<glm::vec3> drag;
  for (int i = 0; i < 10; ++i) drag.emplace_back(0.01f * float(i), 0.05f, 0.0f);
  const ContactPhase all{0, drag.size()};
  EXPECT_NEAR(foot_slide_cm(drag, std::span<const ContactPhase>(&all, 1)), 9.0, 1e-4);
}

TEST(FootPinning, PlantedFeetStayWhereTheContactBegan) {
  // a walk of another performer: each foot the source plants stays within a centimetre of where
  // its contact began (measured on the character's own joints), and slides without pinning
  auto src = engine::assets::bvh_load(clip_path("p4_walk.bvh")).value();
  auto tgt = engine::assets::bvh_load(clip_path("p1_walk.bvh")).value();
  auto rt = retarget_prepare(tgt.skeleton).value();
  auto sm = body_map_auto(src.skeleton).value();
  RetargetOptions o;
  o.fps = src.fps;
  std::array<float, 2> worst{};  // [0] swing only, [1] pinned
  std::size_t phases_seen = 0;
  for (int pinned = 0; pinned < 2; ++pinned) {
    o.pin_feet = pinned == 1;
    auto out = retarget_clip(rt, src, o).value();
    auto s = clip_to_body_stream(src, sm), t = clip_to_body_stream(out, rt.target_map);
    for (BodyJoint foot : {BodyJoint::left_foot, BodyJoint::right_foot}) {
      std::vector<glm::vec3> sf;
      for (const auto& f : s.frames) sf.push_back(f[foot]);
      for (const auto& ph : foot_contacts(sf, src.fps)) {
        phases_seen += pinned;
        const glm::vec3 start = t.frames[ph.begin][foot];
        for (std::size_t i = ph.begin; i < ph.end; ++i) {
          const glm::vec3 d = t.frames[i][foot] - start;
          worst[std::size_t(pinned)] = std::max(worst[std::size_t(pinned)], std::hypot(d.x, d.z));
        }
      }
    }
  }
  EXPECT_GE(phases_seen, 2u);
  EXPECT_LT(worst[1], 0.01f);
  EXPECT_GT(worst[0], worst[1]);
}

TEST(UpperLimbTwist, ElbowsAndKneesBendAboutTheirHinge) {
  // RobotExpressive rests with its arms down; the embedded library raises and bends them.
  // Turning the upper arm and thigh about themselves (the source's bend plane) keeps the elbow
  // and knee turning about their own hinge; swinging each bone alone bends them sideways.
  ENGINE_REQUIRE_DATA(dir, "gltf_humanoids/RobotExpressive");
  auto skeleton = engine::assets::gltf_load_skeleton(dir / "RobotExpressive.glb");
  ASSERT_TRUE(skeleton) << skeleton.error().message;
  auto rt = retarget_prepare(*skeleton).value();
  double swing_sum = 0, twisted_sum = 0;
  int clips = 0;
  for (const auto& e : std::filesystem::directory_iterator(engine::test::source_dir() / "assets" / "motion" / "clips")) {
    if (e.path().extension() != ".bvh") continue;
    SCOPED_TRACE(e.path().filename().string());
    auto src = engine::assets::bvh_load(e.path()).value();
    RetargetOptions o;
    o.pin_feet = false;
    o.hinge_twist = false;
    swing_sum += hinge_off_axis_deg(rt, retarget_clip(rt, src, o).value());
    o.hinge_twist = true;
    auto twisted_clip = retarget_clip(rt, src, o).value();
    twisted_sum += hinge_off_axis_deg(rt, twisted_clip);
    ++clips;
    // the bones still point where the source's do
    auto sm = body_map_auto(src.skeleton).value();
    auto s = clip_to_body_stream(src, sm), t = clip_to_body_stream(twisted_clip, rt.target_map);
    const glm::quat align = glm::angleAxis(-body_heading(s.frames[0].positions), glm::vec3(0, 1, 0));
    for (std::size_t f = 0; f < t.frames.size(); f += 7) {
      const glm::vec3 ds = align * glm::normalize(s.frames[f][BodyJoint::left_hand] - s.frames[f][BodyJoint::left_elbow]);
      const glm::vec3 dt = glm::normalize(t.frames[f][BodyJoint::left_hand] - t.frames[f][BodyJoint::left_elbow]);
      EXPECT_GT(glm::dot(ds, dt), std::cos(glm::radians(2.0f))) << "frame " << f;
    }
  }
  ASSERT_GE(clips, 8);
  EXPECT_LT(twisted_sum, 0.75 * swing_sum) << "mean off-hinge: swing only " << swing_sum / clips << ", twisted " << twisted_sum / clips;
}

TEST(Followers, AnIkDrivenFootMovesWithTheLeg) {
  // RobotExpressive's foot meshes hang on "FootL"/"FootR", IK-driven bones under the root, not
  // on the leg chain (UpperLegL > LowerLegL > LowerLegL_end). Retargeted, each stays where it
  // sat on the leg's end at rest: same distance from the end point, turned with the shank.
  ENGINE_REQUIRE_DATA(dir, "gltf_humanoids/RobotExpressive");
  auto skeleton = engine::assets::gltf_load_skeleton(dir / "RobotExpressive.glb");
  ASSERT_TRUE(skeleton) << skeleton.error().message;
  auto rt = retarget_prepare(*skeleton).value();
  const int foot = skeleton->find("FootL"), shank = skeleton->find("LowerLegL");
  ASSERT_GE(foot, 0);
  ASSERT_GE(shank, 0);
  EXPECT_EQ(rt.target_map.followers[std::size_t(BodyJoint::left_foot)], foot);
  auto src = engine::assets::bvh_load(clip_path("p2_kick.bvh")).value();
  auto out = retarget_clip(rt, src, {}).value();
  std::vector<glm::vec3> gp(skeleton->size());
  std::vector<glm::quat> gr(skeleton->size());
  forward_kinematics(gp, gr, *skeleton, Pose::rest(*skeleton));
  const glm::vec3 rest_end = body_positions(rt.target_map, gp, gr)[std::size_t(BodyJoint::left_foot)];
  const glm::vec3 rest_offset = glm::inverse(gr[std::size_t(shank)]) * (gp[std::size_t(foot)] - rest_end);  // in the shank's frame
  float moved = 0;
  for (std::size_t f = 0; f < out.frames(); f += 3) {
    forward_kinematics(gp, gr, *skeleton, out.pose(f));
    const glm::vec3 end = body_positions(rt.target_map, gp, gr)[std::size_t(BodyJoint::left_foot)];
    const glm::vec3 want = end + gr[std::size_t(shank)] * rest_offset;
    EXPECT_LT(glm::length(gp[std::size_t(foot)] - want), 1e-3f * (1.0f + glm::length(rest_offset))) << "frame " << f;
    moved = std::max(moved, glm::length(end - rest_end));
  }
  EXPECT_GT(moved, 0.05f);  // the kick does move the foot
}

TEST(HandRoll, TheWristsTurnAboutTheForearmCarriesOver) {
  // a wave whose left hand is turned about its forearm by a known, varying angle (the embedded
  // clips have none of their own), onto another performer's skeleton
  auto src = engine::assets::bvh_load(clip_path("p1_wave.bvh")).value();
  auto sm = body_map_auto(src.skeleton).value();
  const int elbow = sm.sources[std::size_t(BodyJoint::left_elbow)].joint, hand = sm.sources[std::size_t(BodyJoint::left_hand)].joint;
  ASSERT_GE(hand, 0);
  ASSERT_NE(hand, elbow);
  std::vector<glm::vec3> gp(src.skeleton.size());
  std::vector<glm::quat> gr(src.skeleton.size());
  std::vector<float> injected;
  for (std::size_t f = 0; f < src.frames(); ++f) {
    Pose p = src.pose(f);
    forward_kinematics(gp, gr, src.skeleton, p);
    const glm::vec3 fore = gp[std::size_t(hand)] - gp[std::size_t(elbow)];
    const float theta = 0.8f * std::sin(float(f) / 10.0f);
    const glm::vec3 local_axis = glm::normalize(glm::inverse(gr[std::size_t(hand)]) * fore);
    p.local_rotations[std::size_t(hand)] = p.local_rotations[std::size_t(hand)] * glm::angleAxis(theta, local_axis);
    src.set_pose(f, p);
    injected.push_back(theta);
  }
  auto tgt = engine::assets::bvh_load(clip_path("p4_walk.bvh")).value();
  auto rt = retarget_prepare(tgt.skeleton).value();
  RetargetOptions o;
  for (int on = 0; on < 2; ++on) {
    o.hand_roll = on == 1;
    auto out = retarget_clip(rt, src, o).value();
    ASSERT_EQ(out.frames(), src.frames());
    float worst_source = 0, worst = 0, largest = 0;
    for (std::size_t f = 0; f < src.frames(); ++f) {
      const float s = body_hand_roll(src.skeleton, sm, src.pose(f), true);
      const float t = body_hand_roll(out.skeleton, rt.target_map, out.pose(f), true);
      worst_source = std::max(worst_source, std::abs(s - injected[f]));
      worst = std::max(worst, std::abs(t - s));
      largest = std::max(largest, std::abs(s));
    }
    EXPECT_LT(worst_source, glm::radians(1.0f));  // the measure sees the injected roll
    if (on) EXPECT_LT(worst, glm::radians(1.0f)) << "hand roll carried over";
    else EXPECT_GT(worst, 0.5f * largest) << "without it the character's hand does not roll";
  }
}
