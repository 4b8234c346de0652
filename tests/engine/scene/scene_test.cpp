// The scene's components and systems without a screen (no GPU): install's phases, clip players
// (re-basing, inertialized transitions, loops), live body puppets, the following camera, errors.

#include <engine/scene/scene.hpp>

#include <engine/assets/body_stream_io.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/input/body_input.hpp>
#include <engine/core/fs.hpp>
#include <engine/scene/inputs.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace engine;
using J = anim::BodyJoint;

namespace {

std::filesystem::path asset(const std::string& rel) { return test::source_dir() / "assets" / rel; }

scene::ClipSource clip_file(const std::string& name) {
  return [name]() -> core::Result<anim::Clip> {
    auto clips = assets::motion_load(asset("motion/clips/" + name + ".bvh"));
    if (!clips) return core::unexpected(clips.error());
    return std::move(clips->front());
  };
}

glm::vec3 hips(const std::array<glm::vec3, anim::kBodyJoints>& b) {
  return 0.5f * (b[std::size_t(J::left_hip)] + b[std::size_t(J::right_hip)]);
}

double largest_angle_deg(const anim::Pose& a, const anim::Pose& b) {
  double worst = 0;
  for (std::size_t j = 0; j < a.size(); ++j) {
    double d = std::min(1.0, double(std::abs(glm::dot(a.local_rotations[j], b.local_rotations[j]))));
    worst = std::max(worst, glm::degrees(2.0 * std::acos(d)));
  }
  return worst;
}

struct World {
  ecs::Registry reg;
  ecs::Schedule schedule;
  core::FrameClock clock = core::FrameClock::fixed_step(1.0 / 30.0);
  scene::RigId rig = 0;
  World() {
    EXPECT_TRUE(input::install(reg, schedule));
    EXPECT_TRUE(scene::install(reg, schedule));
    auto loaded = scene::rig_load(asset("characters/humanoid.glb"));
    EXPECT_TRUE(loaded) << loaded.error().message;
    rig = scene::rig_add(reg, std::move(*loaded));
  }
  ecs::Entity character() {
    auto e = reg.create();
    reg.emplace<scene::Drawable>(e).rig = rig;
    return e;
  }
  void run(int frames) {
    for (int f = 0; f < frames; ++f) schedule.run(reg, clock.tick());
  }
  std::array<glm::vec3, anim::kBodyJoints> body(ecs::Entity e) { return scene::drawable_body(scene::rig_get(reg, rig), reg.get<scene::Drawable>(e)); }
};

}  // namespace

TEST(Scene, InstallAddsItsPhasesAroundTheEnginesOwn) {
  World w;
  EXPECT_EQ(w.schedule.phases(), (std::vector<std::string>{"input", "update", "animation", "frame", "render", "present"}));
  const auto order = w.schedule.order();
  ASSERT_TRUE(scene::install(w.reg, w.schedule));  // a second install adds nothing
  EXPECT_EQ(w.schedule.order(), order);
  auto pos = [&](const std::string& s) { return std::find(order.begin(), order.end(), s) - order.begin(); };
  EXPECT_LT(pos("animation/scene.puppets"), pos("animation/scene.animation"));
  EXPECT_LT(pos("frame/scene.camera"), pos("frame/scene.begin_frame"));
  EXPECT_LT(pos("render/scene.draw_models"), pos("present/scene.end_frame"));
  EXPECT_LT(pos("present/scene.end_frame"), pos("present/scene.write_frames"));
  ecs::Registry r2;
  ecs::Schedule no_animation(std::vector<std::string>{"input", "update"});
  EXPECT_FALSE(scene::install(r2, no_animation));
}

TEST(ClipPlayer, AClipStartsWhereTheCharacterStandsAndBlendsInWithoutAJump) {
  World w;
  auto e = w.character();
  ASSERT_TRUE(scene::play_clip(w.reg, e, "p1_walk", 0.0, clip_file("p1_walk")));
  w.run(60);
  const auto before = w.body(e);
  const auto pose_before = w.reg.get<scene::Drawable>(e).pose;
  ASSERT_GT(glm::length(glm::vec2(hips(before).x, hips(before).z)), 0.5f) << "two seconds of walking go somewhere";
  const float heading = anim::body_heading(before);
  ASSERT_TRUE(scene::play_clip(w.reg, e, "p1_kick", 0.5, clip_file("p1_kick")));
  const auto& player = w.reg.get<scene::ClipPlayer>(e);
  EXPECT_EQ(player.clip_name, "p1_kick");
  EXPECT_EQ(player.plays, 2u);
  // the new clip's own pose at the offset stands at the character's hips, facing its way
  const auto target = scene::rig_body(scene::rig_get(w.reg, w.rig), scene::clip_player_sample(player, player.time_s));
  EXPECT_NEAR(hips(target).x, hips(before).x, 1e-3);
  EXPECT_NEAR(hips(target).z, hips(before).z, 1e-3);
  EXPECT_NEAR(std::remainder(anim::body_heading(target) - heading, 2.0 * M_PI), 0.0, 1e-3);
  // one frame later the character has barely moved (inertialization), a second later it is the clip
  w.run(1);
  EXPECT_LT(largest_angle_deg(w.reg.get<scene::Drawable>(e).pose, pose_before), 10.0);
  EXPECT_LT(glm::length(hips(w.body(e)) - hips(before)), 0.05f);
  w.run(30);
  EXPECT_LT(largest_angle_deg(w.reg.get<scene::Drawable>(e).pose, scene::clip_player_sample(player, player.time_s)), 1.0);
}

TEST(ClipPlayer, ALoopStartsOverWhereTheClipEnded) {
  World w;
  auto e = w.character();
  ASSERT_TRUE(scene::play_clip(w.reg, e, "p1_walk", 0.0, clip_file("p1_walk")));
  const double duration = w.reg.get<scene::ClipPlayer>(e).clip->duration_s();
  float largest_step = 0;
  auto prev = hips(w.body(e));
  w.run(1);
  prev = hips(w.body(e));
  for (int f = 0; f < int(duration * 30.0 * 2.5); ++f) {
    w.run(1);
    const auto now = hips(w.body(e));
    largest_step = std::max(largest_step, glm::length(now - prev));
    prev = now;
  }
  EXPECT_LT(largest_step, 0.1f) << "the loop point jumps";  // walking covers ~5 cm a frame
  EXPECT_EQ(w.reg.get<scene::ClipPlayer>(e).plays, 1u);
  EXPECT_LT(w.reg.get<scene::ClipPlayer>(e).time_s, duration);
}

TEST(ClipPlayer, ErrorsNameWhatIsMissing) {
  World w;
  auto nobody = w.reg.create();
  auto s = scene::play_clip(w.reg, nobody, "p1_walk", 0.0, clip_file("p1_walk"));
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("Drawable"), std::string::npos);
  auto e = w.character();
  auto bad = scene::play_clip(w.reg, e, "nope", 0.0, clip_file("no_such_clip"));
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("no_such_clip"), std::string::npos);
  EXPECT_FALSE(w.reg.has<scene::ClipPlayer>(e));
  auto not_a_character = scene::rig_load(test::source_dir() / "README.md");
  EXPECT_FALSE(not_a_character);
}

TEST(BodyPuppet, TheTrackedBodyDrivesTheCharacterAndLostBonesHoldStill) {
  World w;
  auto stream = assets::body_stream_load(asset("motion/streams/p5_wave.csv")).value();
  for (std::size_t k = 40; k < 50; ++k) stream.frames[k].confidence[std::size_t(J::right_hand)] = 0.0f;  // the sensor loses a hand
  auto performer = w.reg.create();
  w.reg.emplace<input::BodyInput>(performer).source = std::make_unique<input::RecordedSource>(stream, false, "wave", 0.0);
  auto e = w.character();
  w.reg.emplace<scene::BodyPuppet>(e).body = performer;
  const auto& rig = scene::rig_get(w.reg, w.rig);
  const int elbow = rig.retargeter.target_map.sources[std::size_t(J::right_elbow)].joint;
  ASSERT_GE(elbow, 0);
  glm::quat held{1, 0, 0, 0};
  int seen = 0, lost = 0;
  for (std::size_t f = 0; f < 60; ++f) {
    w.run(1);
    const auto& puppet = w.reg.get<scene::BodyPuppet>(e);
    const auto& frame = *std::find_if(stream.frames.begin(), stream.frames.end(),
                                      [&](const anim::BodyFrame& b) { return std::abs(b.time_s - stream.frames.front().time_s - puppet.body_time_s) < 1e-9; });
    const auto body = w.body(e);
    // the forearm points where the performer's does, while the hand is seen
    const glm::vec3 want = glm::normalize(frame[J::right_hand] - frame[J::right_elbow]);
    const glm::vec3 got = glm::normalize(body[std::size_t(J::right_hand)] - body[std::size_t(J::right_elbow)]);
    const float elevation_want = std::acos(want.y), elevation_got = std::acos(got.y);
    const glm::quat rot = w.reg.get<scene::Drawable>(e).pose.local_rotations[std::size_t(elbow)];
    if (frame.conf(J::right_hand) > 0.0f && frame.conf(J::right_elbow) > 0.0f) {
      EXPECT_NEAR(elevation_got, elevation_want, 1e-3) << "frame " << f;
      held = rot;
      ++seen;
    } else {
      ++lost;
      EXPECT_LT(largest_angle_deg(anim::Pose{{glm::vec3(0.0f)}, {rot}}, anim::Pose{{glm::vec3(0.0f)}, {held}}), 1e-3)
          << "the lost forearm moved at frame " << f;
    }
  }
  EXPECT_GE(seen, 30);
  EXPECT_GE(lost, 10);
  EXPECT_EQ(w.reg.get<scene::BodyPuppet>(e).performances, 1u);
}

TEST(FollowCamera, KeepsItsTargetsCentred) {
  World w;
  auto a = w.character(), b = w.character();
  w.reg.get<scene::Drawable>(a).transform = glm::translate(glm::mat4(1.0f), glm::vec3(-1.0f, 0.0f, 0.0f));
  w.reg.get<scene::Drawable>(b).transform = glm::translate(glm::mat4(1.0f), glm::vec3(1.0f, 0.0f, 2.0f));
  auto cam = w.reg.create();
  w.reg.emplace<scene::FollowCamera>(cam).targets = {a, b};
  w.run(1);
  const auto& c = w.reg.get<scene::FollowCamera>(cam);
  EXPECT_NEAR(c.centre.x, 0.0f, 0.05f);
  EXPECT_NEAR(c.centre.z, 1.0f, 0.1f);
  // both characters' hips are in front of the camera (clip-space w > 0) and inside the view
  for (auto e : {a, b}) {
    const glm::vec4 p = c.camera.view_proj() * glm::vec4(hips(w.body(e)), 1.0f);
    ASSERT_GT(p.w, 0.0f);
    EXPECT_LT(std::abs(p.x / p.w), 1.0f);
    EXPECT_LT(std::abs(p.y / p.w), 1.0f);
  }
}

// Joint `node` of the default character made 1.5x thicker in drawable d: each point of the mesh
// skinned to it alone lies 1.5x as far from the line through nodes `from` and `to` (its bone, as
// drawn) as before, at the same place along it; a point not skinned to it does not move, nor does
// any body joint. Returns how many points were thickened.
int expect_thickened(const scene::CharacterRig& rig, scene::Drawable d, int node, int from, int to) {
  const auto body_before = scene::drawable_body(rig, d);
  const auto m_before = scene::drawable_matrices(rig, d);
  d.joint_girth.assign(rig.skeleton.size(), 1.0f);
  d.joint_girth[std::size_t(node)] = 1.5f;
  const auto body_after = scene::drawable_body(rig, d);
  const auto m_after = scene::drawable_matrices(rig, d);
  for (std::size_t j = 0; j < anim::kBodyJoints; ++j) EXPECT_LT(glm::length(body_after[j] - body_before[j]), 1e-6f) << anim::body_joint_name(j);
  const glm::vec3 a(m_before.node_globals[std::size_t(from)][3]);
  const glm::vec3 axis = glm::normalize(glm::vec3(m_before.node_globals[std::size_t(to)][3]) - a);
  EXPECT_EQ(rig.model.skins.size(), 1u);
  const auto& skin = rig.model.skins[0];
  int k_node = -1;
  for (std::size_t k = 0; k < skin.joints.size(); ++k)
    if (skin.joints[k] == node) k_node = int(k);
  EXPECT_GE(k_node, 0);
  int thickened = 0, still = 0;
  for (const auto& mesh : rig.model.meshes)
    for (const auto& prim : mesh.primitives) {
      EXPECT_FALSE(prim.joints.empty());
      const auto before = assets::model_skin_positions(prim, m_before.palette, glm::mat4(1.0f));
      const auto after = assets::model_skin_positions(prim, m_after.palette, glm::mat4(1.0f));
      for (std::size_t v = 0; v < prim.positions.size(); ++v) {
        float on_joint = 0.0f;
        for (int c = 0; c < 4; ++c) on_joint += prim.joints[v][c] == k_node ? prim.weights[v][c] : 0.0f;
        if (on_joint == 0.0f) {
          EXPECT_LT(glm::length(after[v] - before[v]), 1e-6f) << "vertex " << v;
          ++still;
        } else if (on_joint > 0.999f) {
          const glm::vec3 pb = before[v] - a, pa = after[v] - a;
          const glm::vec3 rb = pb - glm::dot(pb, axis) * axis, ra = pa - glm::dot(pa, axis) * axis;
          EXPECT_NEAR(glm::dot(pa, axis), glm::dot(pb, axis), 1e-4f) << "vertex " << v;
          EXPECT_NEAR(glm::length(ra), 1.5f * glm::length(rb), 1e-4f) << "vertex " << v;
          if (glm::length(rb) > 1e-3f) {  // the same way out from the axis (a point on it stays there)
            EXPECT_LT(glm::length(glm::normalize(ra) - glm::normalize(rb)), 1e-3f) << "vertex " << v;
          }
          ++thickened;
        }
      }
    }
  EXPECT_GT(still, thickened);
  return thickened;
}

// The node whose parent is `node` (the first one).
int child_of(const scene::CharacterRig& rig, int node) {
  for (std::size_t n = 0; n < rig.model.nodes.size(); ++n)
    if (rig.model.nodes[n].parent == node) return int(n);
  return -1;
}

TEST(Drawable, JointGirthThickensOnlyTheMeshAcrossItsBone) {
  auto rig = scene::rig_load(asset("characters/humanoid.glb"));
  ASSERT_TRUE(rig) << rig.error().message;
  const auto& src = rig->retargeter.target_map.sources;
  // the left upper arm, the arm raised and the body moved (the palette built from moved node
  // globals): about the shoulder-elbow line
  const int arm = src[std::size_t(J::left_shoulder)].joint;
  ASSERT_GE(arm, 0);
  const int forearm = child_of(*rig, arm);
  ASSERT_GE(forearm, 0);
  scene::Drawable d;
  d.posed = true;
  d.pose = anim::Pose::rest(rig->skeleton);
  d.pose.local_rotations[std::size_t(arm)] = glm::angleAxis(glm::radians(50.0f), glm::normalize(glm::vec3(0.2f, 0.3f, 1.0f)));
  d.transform = glm::translate(glm::mat4(1.0f), glm::vec3(0.4f, 0.0f, -2.0f));
  EXPECT_GT(expect_thickened(*rig, d, arm, arm, forearm), 0);
  // the head, a joint with no child joint, in place (the model's own matrices) and tilted: about
  // the line its bone comes in on, from the neck
  const int head = src[std::size_t(J::head)].joint;
  ASSERT_GE(head, 0);
  ASSERT_LT(child_of(*rig, head), 0) << "the head has no child joint in this rig";
  const int neck = rig->model.nodes[std::size_t(head)].parent;
  ASSERT_GE(neck, 0);
  scene::Drawable still;
  still.posed = true;
  still.pose = anim::Pose::rest(rig->skeleton);
  still.pose.local_rotations[std::size_t(neck)] = glm::angleAxis(glm::radians(30.0f), glm::vec3(1.0f, 0.0f, 0.0f));
  EXPECT_GT(expect_thickened(*rig, still, head, neck, head), 0);
}

TEST(Drawable, JointScaleGrowsALimbAndItsMeshFromItsJoint) {
  // the left upper arm scaled 1.25x: the elbow and hand move 1.25x further from the shoulder along
  // the same directions, nothing else moves, and the node matrices the mesh is drawn with agree
  // (their hand is where drawable_body puts it, and their upper arm is 1.25x bigger)
  auto rig = scene::rig_load(asset("characters/humanoid.glb"));
  ASSERT_TRUE(rig) << rig.error().message;
  const auto& src = rig->retargeter.target_map.sources;
  scene::Drawable d;
  const auto before = scene::drawable_body(*rig, d);
  const auto nodes_before = scene::drawable_matrices(*rig, d).node_globals;
  const int arm = src[std::size_t(J::left_shoulder)].joint;
  ASSERT_GE(arm, 0);
  d.joint_scale.assign(rig->skeleton.size(), 1.0f);
  d.joint_scale[std::size_t(arm)] = 1.25f;
  const auto after = scene::drawable_body(*rig, d);
  const auto nodes_after = scene::drawable_matrices(*rig, d).node_globals;
  const glm::vec3 shoulder = before[std::size_t(J::left_shoulder)];
  for (J j : {J::left_elbow, J::left_hand}) {
    const glm::vec3 expected = shoulder + 1.25f * (before[std::size_t(j)] - shoulder);
    EXPECT_LT(glm::length(after[std::size_t(j)] - expected), 1e-4f) << anim::body_joint_name(std::size_t(j));
  }
  for (J j : {J::head, J::neck, J::torso, J::right_hand, J::left_foot, J::right_foot, J::left_shoulder})
    EXPECT_LT(glm::length(after[std::size_t(j)] - before[std::size_t(j)]), 1e-5f) << anim::body_joint_name(std::size_t(j));
  const int hand = src[std::size_t(J::left_hand)].joint;
  ASSERT_GE(hand, 0);
  const glm::vec3 offset = src[std::size_t(J::left_hand)].local_offset;
  // the hand joint's node, as the mesh is drawn (its point at the body joint's offset, scaled)
  const glm::vec3 drawn = glm::vec3(nodes_after[std::size_t(hand)] * glm::vec4(offset / rig->parent_scale[std::size_t(hand)], 1.0f));
  const glm::vec3 drawn_before = glm::vec3(nodes_before[std::size_t(hand)] * glm::vec4(offset / rig->parent_scale[std::size_t(hand)], 1.0f));
  EXPECT_LT(glm::length(drawn_before - before[std::size_t(J::left_hand)]), 1e-3f);
  EXPECT_LT(glm::length(drawn - after[std::size_t(J::left_hand)]), 1e-3f);
  // the upper arm's own node: 1.25x the scale of before, along each axis
  const glm::mat3 a(nodes_after[std::size_t(arm)]), b(nodes_before[std::size_t(arm)]);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(glm::length(a[c]) / glm::length(b[c]), 1.25, 1e-4);
}

// found by a hostile-input sweep (2026-12-25): a stream with a header and no rows made the demos
// run idle and exit 0, where `mosearch query` refuses it
TEST(Playlist, AStreamWithNoFramesIsRefused) {
  const auto file = test::temp_dir() / "empty.csv";
  anim::BodyStream none;
  ASSERT_TRUE(core::write_file_atomic(file, assets::body_stream_write(none)));
  auto list = scene::playlist_load({file.string()}, "", nullptr);
  ASSERT_FALSE(list);
  EXPECT_NE(list.error().message.find("empty.csv: the stream has no frames"), std::string::npos) << list.error().message;
}
