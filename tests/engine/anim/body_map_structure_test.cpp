// Body mapping by skeleton structure (issue 13, item 2): generic joint names map by the rest
// pose's geometry; the Fox is refused; characters that map by name keep their mapping.

#include <engine/anim/body_map.hpp>
#include <engine/anim/pose.hpp>

#include "test_support.hpp"

#include <engine/assets/motion_import.hpp>

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <array>
#include <string>
#include <vector>

using namespace engine;
using anim::BodyJoint;

namespace {

// NiTE order: head neck lshoulder rshoulder lelbow relbow lhand rhand torso lhip rhip lknee rknee lfoot rfoot
using BodyNames = std::array<std::string, anim::kBodyJoints>;

BodyNames mapped_names(const anim::Skeleton& s, const anim::BodyMapping& m) {
  BodyNames out;
  for (std::size_t b = 0; b < anim::kBodyJoints; ++b) out[b] = s.name(std::size_t(m.sources[b].joint));
  return out;
}

int joint_of(const anim::BodyMapping& m, BodyJoint b) { return m.sources[std::size_t(b)].joint; }

// A humanoid with generic names j0..j40 in a T-pose, Y-up metres, facing +z (its left is +x):
// armature root, hips, three spine joints to the upper chest, neck, head and a head end; each
// arm a clavicle, upper arm, an inline upper-arm twist bone, forearm, forearm twist, hand, two
// fingers and a thumb; each leg hip, knee, ankle, toe, toe end; a zero-length leaf at the hips
// (a mesh node). Bone lengths are a 1.7 m person's.
struct Layout {
  std::vector<int> parents;
  std::vector<glm::vec3> offsets;  ///< world offsets (every rest rotation below the root is identity)
};

Layout generic_humanoid() {
  Layout l;
  auto add = [&](int parent, glm::vec3 offset) {
    l.parents.push_back(parent);
    l.offsets.push_back(offset);
    return int(l.parents.size()) - 1;
  };
  add(-1, {0, 0, 0});                 // 0 armature
  add(0, {0, 0.95f, 0});              // 1 hips
  add(1, {0, 0.12f, 0});              // 2 spine
  add(2, {0, 0.15f, 0});              // 3 chest
  add(3, {0, 0.15f, 0});              // 4 upper chest
  add(4, {0, 0.12f, 0});              // 5 neck
  add(5, {0, 0.10f, 0});              // 6 head
  add(6, {0, 0.18f, 0});              // 7 head end
  for (float side : {1.0f, -1.0f}) {  // 8..18 left arm, 19..29 right arm
    int clav = add(4, {side * 0.06f, 0.05f, 0});
    int upper = add(clav, {side * 0.12f, 0, 0});
    int twist = add(upper, {side * 0.14f, 0, 0});
    int fore = add(twist, {side * 0.14f, 0, 0});
    int twist2 = add(fore, {side * 0.12f, 0, 0});
    int hand = add(twist2, {side * 0.12f, 0, 0});
    int f1 = add(hand, {side * 0.08f, 0, 0.03f});
    add(f1, {side * 0.04f, 0, 0});
    int f2 = add(hand, {side * 0.09f, 0, 0});
    add(f2, {side * 0.04f, 0, 0});
    add(hand, {side * 0.03f, 0, 0.04f});
  }
  for (float side : {1.0f, -1.0f}) {  // 30..34 left leg, 35..39 right leg
    int hip = add(1, {side * 0.09f, -0.05f, 0});
    int knee = add(hip, {0, -0.42f, 0.01f});
    int ankle = add(knee, {0, -0.42f, -0.02f});
    int toe = add(ankle, {0, -0.05f, 0.12f});
    add(toe, {0, 0, 0.05f});
  }
  add(1, {0, 0, 0});  // 40 a mesh node at the hips
  return l;
}

// The joints a correct mapping of generic_humanoid() picks, in NiTE order.
constexpr std::array<int, anim::kBodyJoints> kGenericExpected = {6, 5, 9, 20, 11, 22, 13, 24, 3, 30, 35, 31, 36, 32, 37};

// The layout as a skeleton whose root carries `root_rotation`, with every offset below it in
// the root's frame and multiplied by `scale` (a glTF node scale of 100 is baked so by the loader).
anim::Skeleton make_skeleton(const Layout& l, glm::quat root_rotation = glm::quat(1, 0, 0, 0), float scale = 1.0f,
                             std::vector<std::string> names = {}) {
  anim::SkeletonDesc d;
  d.parents = l.parents;
  for (std::size_t j = 0; j < l.parents.size(); ++j) {
    if (names.size() <= j || names[j].empty()) d.names.push_back("j" + std::to_string(j));
    else d.names.push_back(names[j]);
    d.offsets.push_back(j == 0 ? l.offsets[j] : glm::inverse(root_rotation) * (scale * l.offsets[j]));
    d.rest_rotations.push_back(j == 0 ? root_rotation : glm::quat(1, 0, 0, 0));
  }
  return anim::Skeleton::create(d).value();
}

void expect_joints(const anim::BodyMapping& m, const std::array<int, anim::kBodyJoints>& expected) {
  for (std::size_t b = 0; b < anim::kBodyJoints; ++b)
    EXPECT_EQ(m.sources[b].joint, expected[b]) << anim::body_joint_name(b);
}

std::array<int, anim::kBodyJoints> mirrored(const std::array<int, anim::kBodyJoints>& e) {
  std::array<int, anim::kBodyJoints> out{};
  for (std::size_t b = 0; b < anim::kBodyJoints; ++b) out[std::size_t(anim::body_joint_mirror(BodyJoint(b)))] = e[b];
  return out;
}

}  // namespace

TEST(BodyMapStructure, GenericNamesMapByStructure) {
  auto s = make_skeleton(generic_humanoid());
  auto m = anim::body_map_auto(s);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->method, anim::BodyMapMethod::structure);
  expect_joints(*m, kGenericExpected);
}

TEST(BodyMapStructure, MirroredSkeletonSwapsLeftAndRight) {
  // x negated: the joints built on +x now lie on the character's right (it still faces +z: its toes say so)
  Layout l = generic_humanoid();
  for (auto& o : l.offsets) o.x = -o.x;
  auto m = anim::body_map_structure(make_skeleton(l));
  ASSERT_TRUE(m) << m.error().message;
  expect_joints(*m, mirrored(kGenericExpected));
}

TEST(BodyMapStructure, RotatedScaledRootsChangeNothing) {
  const Layout l = generic_humanoid();
  struct Case {
    const char* what;
    glm::quat root;
    float scale;
  };
  for (const Case& c : {Case{"Blender armature: -90 deg about x, 100x scale", glm::angleAxis(glm::radians(-90.0f), glm::vec3(1, 0, 0)), 100.0f},
                        Case{"+90 deg about x, 0.01x", glm::angleAxis(glm::radians(90.0f), glm::vec3(1, 0, 0)), 0.01f},
                        Case{"turned to face -z", glm::angleAxis(glm::radians(180.0f), glm::vec3(0, 1, 0)), 1.0f},
                        Case{"lying along +x", glm::angleAxis(glm::radians(-90.0f), glm::vec3(0, 0, 1)), 1.0f}}) {
    SCOPED_TRACE(c.what);
    auto m = anim::body_map_structure(make_skeleton(l, c.root, c.scale));
    ASSERT_TRUE(m) << m.error().message;
    expect_joints(*m, kGenericExpected);
  }
}

TEST(BodyMapStructure, GltfFileWithScaledRotatedArmature) {
  // the same rig as a glTF file, as Blender writes one: an armature node turned -90 deg about x
  // with scale 100, the joints' translations in its (centimetre-scaled) frame; the loader bakes
  // the scale, the mapping sees a 1.7 m person standing up
  const Layout l = generic_humanoid();
  const glm::quat root = glm::angleAxis(glm::radians(-90.0f), glm::vec3(1, 0, 0));
  std::string nodes;
  for (std::size_t j = 0; j < l.parents.size(); ++j) {
    const glm::vec3 t = j == 0 ? glm::vec3(0.0f) : glm::inverse(root) * l.offsets[j] / 100.0f;
    std::string children;
    for (std::size_t c = 0; c < l.parents.size(); ++c)
      if (l.parents[c] == int(j)) children += (children.empty() ? "" : ",") + std::to_string(c);
    nodes += fmt::format("{}{{\"name\":\"j{}\",\"translation\":[{},{},{}]{}{}}}", j ? "," : "", j, t.x, t.y, t.z,
                         j == 0 ? fmt::format(",\"rotation\":[{},{},{},{}],\"scale\":[100,100,100]", root.x, root.y, root.z, root.w)
                                : std::string(),
                         children.empty() ? std::string() : ",\"children\":[" + children + "]");
  }
  const auto path = test::temp_dir() / "generic_armature.gltf";
  ASSERT_TRUE(core::write_file_atomic(path, "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],"
                                            "\"nodes\":[" + nodes + "]}"));
  auto s = assets::gltf_load_skeleton(path);
  ASSERT_TRUE(s) << s.error().message;
  auto m = anim::body_map_auto(*s, path.string());
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->method, anim::BodyMapMethod::structure);
  for (std::size_t b = 0; b < anim::kBodyJoints; ++b)
    EXPECT_EQ(s->name(std::size_t(m->sources[b].joint)), "j" + std::to_string(kGenericExpected[b])) << anim::body_joint_name(b);
  EXPECT_NEAR(anim::body_standing_height(*s, *m), 1.6, 0.15);
}

TEST(BodyMapStructure, NamesFirstThenStructureForTheRest) {
  const Layout l = generic_humanoid();
  std::vector<std::string> names(l.parents.size());
  names[13] = "LeftHand", names[24] = "RightHand";
  auto m = anim::body_map_auto(make_skeleton(l, glm::quat(1, 0, 0, 0), 1.0f, names));
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->method, anim::BodyMapMethod::names_and_structure);
  expect_joints(*m, kGenericExpected);
  // names that contradict the geometry (LeftHand on the character's right) are not trusted
  std::swap(names[13], names[24]);
  auto lied = anim::body_map_auto(make_skeleton(l, glm::quat(1, 0, 0, 0), 1.0f, names));
  ASSERT_TRUE(lied) << lied.error().message;
  EXPECT_EQ(lied->method, anim::BodyMapMethod::structure);
  expect_joints(*lied, kGenericExpected);
}

TEST(BodyMapStructure, MapFileStaysTheOverride) {
  auto s = make_skeleton(generic_humanoid());
  auto automatic = anim::body_map_auto(s).value();
  auto m = anim::body_map_parse("left_hand = j14\n", "rig.map", s, &automatic);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->method, anim::BodyMapMethod::map_file);
  EXPECT_EQ(joint_of(*m, BodyJoint::left_hand), 14);
  EXPECT_EQ(joint_of(*m, BodyJoint::right_hand), kGenericExpected[std::size_t(BodyJoint::right_hand)]);
}

TEST(BodyMapStructure, NonHumanoidsSayWhatIsMissing) {
  // a snake: one chain
  Layout snake;
  for (int j = 0; j < 12; ++j) snake.parents.push_back(j - 1), snake.offsets.push_back({0, 0, 0.1f});
  auto m = anim::body_map_auto(make_skeleton(snake), "snake.glb");
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().message.rfind("snake.glb: ", 0), 0u) << m.error().message;
  EXPECT_NE(m.error().message.find("no joint where two legs and a spine meet"), std::string::npos) << m.error().message;
  // legs and a spine but no arms: cut both arms off the humanoid (their joints reparented as leaves of the head end)
  Layout armless = generic_humanoid();
  for (std::size_t j = 8; j <= 29; ++j) armless.parents[j] = 7, armless.offsets[j] = {0, 0, 0};
  auto a = anim::body_map_structure(make_skeleton(armless));
  ASSERT_FALSE(a);
  EXPECT_NE(a.error().message.find("no joint up its spine where two arms and a neck branch off"), std::string::npos)
      << a.error().message;
}

TEST(BodyMapStructure, CesiumManMapsByStructure) {
  ENGINE_REQUIRE_DATA(dir, "gltf_khronos_samples/CesiumMan");
  const auto path = dir / "glTF-Binary" / "CesiumMan.glb";
  auto s = assets::gltf_load_skeleton(path);
  ASSERT_TRUE(s) << s.error().message;
  auto m = anim::body_map_auto(*s, path.string());
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->method, anim::BodyMapMethod::structure);
  // from the file's glTF JSON: the skin's joints by their (generic) names; each arm chain is
  // three joints from torso_joint_3 (shoulder, elbow, wrist leaf: "__4_", "__3_", "__2_" on the
  // left, "R", "R__2_", "R__3_" on the right), each leg hip _1, knee _2, ankle _3, toe _5; the
  // neck chain neck_joint_1 -> neck_joint_2
  const BodyNames expected = {"Skeleton_neck_joint_2", "Skeleton_neck_joint_1", "Skeleton_arm_joint_L__4_",
                              "Skeleton_arm_joint_R", "Skeleton_arm_joint_L__3_", "Skeleton_arm_joint_R__2_",
                              "Skeleton_arm_joint_L__2_", "Skeleton_arm_joint_R__3_", "Skeleton_torso_joint_2",
                              "leg_joint_L_1", "leg_joint_R_1", "leg_joint_L_2", "leg_joint_R_2", "leg_joint_L_3",
                              "leg_joint_R_3"};
  EXPECT_EQ(mapped_names(*s, *m), expected);
  // plausible rest body: head above neck above hips above knees above feet (CesiumMan's Z_UP
  // node turns it Y-up), and facing +z as glTF characters do (its toes are in front of its
  // ankles), so its left hand is at +x
  auto g = anim::global_positions(*s, anim::Pose::rest(*s));
  auto at = [&](BodyJoint b) { return g[std::size_t(joint_of(*m, b))]; };
  EXPECT_GT(at(BodyJoint::head).y, at(BodyJoint::neck).y);
  EXPECT_GT(at(BodyJoint::neck).y, at(BodyJoint::left_hip).y);
  EXPECT_GT(at(BodyJoint::left_hip).y, at(BodyJoint::left_knee).y);
  EXPECT_GT(at(BodyJoint::right_knee).y, at(BodyJoint::right_foot).y);
  EXPECT_GT(g[std::size_t(s->find("leg_joint_L_5"))].z, at(BodyJoint::left_foot).z);
  EXPECT_GT(at(BodyJoint::left_hand).x, at(BodyJoint::right_hand).x);
  EXPECT_GT(at(BodyJoint::left_hip).x, at(BodyJoint::right_hip).x);
  // standing height from the mapping: about the model's 1.4 m
  EXPECT_NEAR(anim::body_standing_height(*s, *m), 1.3, 0.25);
}

TEST(BodyMapStructure, FoxIsRefusedAsNotHumanoid) {
  ENGINE_REQUIRE_DATA(dir, "gltf_khronos_samples/Fox");
  const auto path = dir / "glTF-Binary" / "Fox.glb";
  auto s = assets::gltf_load_skeleton(path);
  ASSERT_TRUE(s) << s.error().message;
  auto m = anim::body_map_auto(*s, path.string());
  ASSERT_FALSE(m);
  const std::string& msg = m.error().message;
  EXPECT_EQ(msg.rfind(path.string() + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find("not a humanoid"), std::string::npos) << msg;
  EXPECT_NE(msg.find("four-legged"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

TEST(BodyMapStructure, NamesOffTheBodysChainAreLeftToTheStructure) {
  // RobotExpressive names an IK control "LegL" (beside LowerLegL), an IK-driven "FootL" outside
  // the leg, mesh holders "HandL"/"HandR" outside the armature and a control "Torso" off the
  // spine; the bones are UpperLegL > LowerLegL > LowerLegL_end and LowerArmL > Palm*L (read off
  // the file's node tree). Names that leave the chain go; the structure maps the body.
  ENGINE_REQUIRE_DATA(dir, "gltf_humanoids/RobotExpressive");
  auto s = assets::gltf_load_skeleton(dir / "RobotExpressive.glb");
  ASSERT_TRUE(s) << s.error().message;
  auto m = anim::body_map_auto(*s, "RobotExpressive.glb");
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_NE(m->method, anim::BodyMapMethod::names);
  const BodyNames got = mapped_names(*s, *m);
  using J = anim::BodyJoint;
  auto at = [&](J j) { return got[std::size_t(j)]; };
  EXPECT_EQ(at(J::left_knee), "LowerLegL");
  EXPECT_EQ(at(J::right_knee), "LowerLegR");
  EXPECT_EQ(at(J::left_foot), "LowerLegL_end");
  EXPECT_EQ(at(J::right_foot), "LowerLegR_end");
  EXPECT_EQ(at(J::left_elbow), "LowerArmL");
  EXPECT_EQ(at(J::right_elbow), "LowerArmR");
  EXPECT_EQ(at(J::left_hand).rfind("Palm", 0), 0u) << at(J::left_hand);
  EXPECT_EQ(at(J::right_hand).rfind("Palm", 0), 0u) << at(J::right_hand);
  EXPECT_EQ(at(J::head), "Head");
  EXPECT_NE(at(J::torso), "Torso");
  for (J j : {J::left_knee, J::left_foot, J::left_hand, J::torso}) EXPECT_NE(at(j), "LegL") << anim::body_joint_name(j);
}

TEST(BodyMapStructure, NamedCharactersKeepTheirMapping) {
  // the mappings names gave before structure mapping existed (read off the files' joint names)
  struct Case {
    std::filesystem::path path;
    BodyNames expected;
    bool structure_agrees;  ///< structure alone finds the same joints
  };
  const auto data = test::data_dir() / "gltf_humanoids";
  const std::vector<Case> cases = {
      {test::source_dir() / "assets/characters/humanoid.glb",
       {"Head", "Neck", "LeftArm", "RightArm", "LeftForeArm", "RightForeArm", "LeftHand", "RightHand", "Spine1", "LeftUpLeg",
        "RightUpLeg", "LeftLeg", "RightLeg", "LeftFoot", "RightFoot"},
       true},

      {data / "vrm_samples/VRMC_materials_mtoon_UV_Animation_Test/VRMC_materials_mtoon_UV_Animation_Test.vrm",
       {"head", "neck", "upper_arm.L", "upper_arm.R", "lower_arm.L", "lower_arm.R", "hand.L", "hand.R", "chest",
        "upper_leg.L", "upper_leg.R", "lower_leg.L", "lower_leg.R", "foot.L", "foot.R"},
       true},
      {data / "vrm_samples/VRMC_vrm_expressions_isBinary_Overrides/VRMC_vrm_expressions_isBinary_Overrides.vrm",
       {"Head", "Neck", "UpperArm.L", "UpperArm.R", "LowerArm.L", "LowerArm.R", "Hand.L", "Hand.R", "Chest", "UpperLeg.L",
        "UpperLeg.R", "LowerLeg.L", "LowerLeg.R", "Foot.L", "Foot.R"},
       true},
  };
  int checked = 0;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.path.string());
    if (!std::filesystem::exists(c.path)) {
      test::report_partial_skip(c.path.string() + " is absent (set ENGINE_DATA_DIR or place ../shared/data next to the project)");
      continue;
    }
    auto s = assets::gltf_load_skeleton(c.path);
    ASSERT_TRUE(s) << s.error().message;
    auto m = anim::body_map_auto(*s, c.path.string());
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_EQ(m->method, anim::BodyMapMethod::names);
    EXPECT_EQ(mapped_names(*s, *m), c.expected);
    if (c.structure_agrees) {
      // the structure alone, ignoring every name, finds the same body (the torso aside: it is
      // picked the same way from the same neck and hips, so it agrees too)
      auto st = anim::body_map_structure(*s);
      ASSERT_TRUE(st) << st.error().message;
      EXPECT_EQ(mapped_names(*s, *st), c.expected);
    }
    ++checked;
  }
  EXPECT_GE(checked, 1);
}
