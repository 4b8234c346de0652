// Every motion and dataset file under ../shared/data imports, and what it holds obeys physics.
// Skipped with a message when the folder is absent.

#include <engine/anim/body_map.hpp>
#include <engine/assets/bvh.hpp>
#include <engine/assets/kinect_datasets.hpp>
#include <engine/assets/motion_import.hpp>

#include <engine/core/fs.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

using namespace engine;

namespace {
std::vector<std::filesystem::path> files_with_ext(const std::filesystem::path& dir, const std::string& ext) {
  std::vector<std::filesystem::path> out;
  for (auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ext) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}
}  // namespace

TEST(RealData, EveryBvhImportsWithHumanInvariants) {
  ENGINE_REQUIRE_DATA(root, "");
  int files = 0;
  for (const char* sub : {"cmu_bvh_mb", "cmu_bvh_daz", "cmu_bvh_asfnames", "bandai_namco_motion", "cmu_bvh_more"}) {
    if (!std::filesystem::exists(root / sub)) {
      test::report_partial_skip((root / sub).string() + " is absent");
      continue;
    }
    for (const auto& path : files_with_ext(root / sub, ".bvh")) {
      SCOPED_TRACE(path.string());
      assets::BvhOptions o;
      if (std::string(sub) == "cmu_bvh_asfnames") o.fps = 120.0;  // the file's 30 fps is wrong (README)
      auto clip = assets::bvh_load(path, o);
      ASSERT_TRUE(clip) << clip.error().message;
      ++files;
      EXPECT_GT(clip->frames(), 10u);
      auto mapping = anim::body_map_auto(clip->skeleton);
      ASSERT_TRUE(mapping) << mapping.error().message;
      double h = anim::body_standing_height(clip->skeleton, *mapping);
      EXPECT_GE(h, 1.3);
      EXPECT_LE(h, 2.0);
      if (std::string(sub).rfind("cmu_bvh_mb", 0) == 0 || std::string(sub) == "cmu_bvh_daz") {
        // the cgspeed rigs measure 1.38-1.48 m head to toe in their T-pose; our measure runs from
        // the head's centre along the bones, within 2 cm of that
        EXPECT_GE(h, 1.36);
        EXPECT_LE(h, 1.50);
      }
      // bone lengths constant across frames
      auto g = anim::clip_global_positions(*clip);
      for (std::size_t j = 1; j < clip->skeleton.size(); ++j) {
        auto p = std::size_t(clip->skeleton.parent(j));
        float first = glm::length(g(0, j) - g(0, p));
        if (first < 0.01f) continue;
        // a joint with animated translation (Bandai's Hips under joint_Root) is root motion, not a bone
        float moved = 0.0f;
        for (std::size_t f = 0; f < clip->frames(); ++f)
          moved = std::max(moved, glm::length(clip->local_positions(f, j) - clip->local_positions(0, j)));
        if (moved > 0.01f) continue;
        for (std::size_t f = 0; f < clip->frames(); f += 7)
          ASSERT_NEAR(glm::length(g(f, j) - g(f, p)), first, 0.01f * first + 1e-4f) << clip->skeleton.name(j);
      }
      // the feet reach the floor: the lowest foot point over the clip is near y = 0
      float lowest = 1e9f;
      for (auto fj : {anim::BodyJoint::left_foot, anim::BodyJoint::right_foot}) {
        int j = mapping->sources[std::size_t(fj)].joint;
        for (std::size_t f = 0; f < clip->frames(); ++f) lowest = std::min(lowest, g(f, std::size_t(j)).y);
      }
      EXPECT_GT(lowest, -0.10f);
      EXPECT_LT(lowest, 0.20f);
    }
  }
  EXPECT_GT(files, 50);
}

TEST(RealData, Cmu16FrameRateOverride) {
  ENGINE_REQUIRE_DATA(dir, "cmu_bvh_asfnames");
  auto as_written = assets::bvh_load(dir / "16_01.bvh");
  assets::BvhOptions o;
  o.fps = 120.0;
  auto fixed = assets::bvh_load(dir / "16_01.bvh", o);
  ASSERT_TRUE(as_written && fixed);
  EXPECT_NEAR(as_written->fps, 30.0, 0.01);
  EXPECT_DOUBLE_EQ(fixed->fps, 120.0);
  EXPECT_NEAR(as_written->duration_s() / fixed->duration_s(), 4.0, 1e-3);  // file says 0.033333
}

TEST(RealData, CgspeedTposeSkippedByDefault) {
  ENGINE_REQUIRE_DATA(dir, "cmu_bvh_mb");
  assets::BvhInfo info;
  auto clip = assets::bvh_load(dir / "02_01.bvh", {}, &info);
  ASSERT_TRUE(clip);
  EXPECT_EQ(info.skipped_frames, 1u);
  EXPECT_EQ(clip->frames(), 343u);  // labels.csv: 344 frames including the T-pose
  EXPECT_NEAR(info.metres_per_unit, 0.056444, 1e-5);
}

// found by a hostile-input sweep (2026-12-25): every duration 0 gave a clip of one frame
TEST(RealData, DeepMimicMotionThatTakesNoTimeIsRefused) {
  ENGINE_REQUIRE_DATA(dir, "deepmimic_motions/motions");
  auto text = core::read_file(dir / "humanoid3d_walk.txt").value();
  auto j = nlohmann::json::parse(text);
  for (auto& frame : j["Frames"]) frame[0] = 0.0;
  const auto motions = test::temp_dir() / "motions";
  std::filesystem::create_directories(motions);
  ASSERT_TRUE(core::write_file_atomic(motions / "humanoid3d_still.txt", j.dump()));
  assets::DeepMimicOptions o;
  o.character = dir.parent_path() / "characters" / "humanoid3d.txt";
  auto clip = assets::deepmimic_load(motions / "humanoid3d_still.txt", o);
  ASSERT_FALSE(clip);
  EXPECT_NE(clip.error().message.find("humanoid3d_still.txt: the motion takes no time"), std::string::npos) << clip.error().message;
}

TEST(RealData, DeepMimicClipsImport) {
  ENGINE_REQUIRE_DATA(dir, "deepmimic_motions/motions");
  for (const auto& path : files_with_ext(dir, ".txt")) {
    SCOPED_TRACE(path.string());
    auto clip = assets::deepmimic_load(path);
    ASSERT_TRUE(clip) << clip.error().message;
    auto m = anim::body_map_auto(clip->skeleton);
    ASSERT_TRUE(m) << m.error().message;
    double h = anim::body_standing_height(clip->skeleton, *m);
    EXPECT_GE(h, 1.3);
    EXPECT_LE(h, 2.0);
  }
}

TEST(RealData, RobotExpressiveHasFourteenAnimations) {
  ENGINE_REQUIRE_DATA(dir, "gltf_humanoids/RobotExpressive");
  auto clips = assets::gltf_load_animations(dir / "RobotExpressive.glb");
  ASSERT_TRUE(clips) << clips.error().message;
  ASSERT_EQ(clips->size(), 14u);
  std::vector<std::string> names;
  for (const auto& c : *clips) names.push_back(c.name);
  EXPECT_NE(std::find(names.begin(), names.end(), "Walking"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "Wave"), names.end());
  EXPECT_TRUE(anim::body_map_auto(clips->front().skeleton));
  for (const auto& c : *clips) EXPECT_TRUE(anim::clip_validate(c)) << c.name;
}

TEST(RealData, UtkinectJointsPlacedAndDuplicatesDropped) {
  ENGINE_REQUIRE_DATA(dir, "utkinect_action3d/joints");
  auto path = dir / "joints_s01_e01.txt";
  auto s = assets::utkinect_load(path);
  ASSERT_TRUE(s) << s.error().message;
  // independent read of the first row: HandLeft is the 8th joint (1-based), columns 1+3*7..
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::istringstream ls(line);
  std::vector<double> v((std::istream_iterator<double>(ls)), std::istream_iterator<double>());
  ASSERT_EQ(v.size(), 61u);
  const auto& f0 = s->frames[0];
  EXPECT_NEAR(f0[anim::BodyJoint::left_hand].x, v[1 + 3 * 7], 1e-5);
  EXPECT_NEAR(f0[anim::BodyJoint::head].y, v[1 + 3 * 3 + 1], 1e-5);
  EXPECT_NEAR(f0.time_s, v[0] / 30.0, 1e-9);
  // left is left: the subject's left shoulder has the smaller x (x toward their right)
  double lx = 0, rx = 0;
  for (const auto& f : s->frames) lx += f[anim::BodyJoint::left_shoulder].x, rx += f[anim::BodyJoint::right_shoulder].x;
  EXPECT_LT(lx, rx);
  for (std::size_t i = 1; i < s->frames.size(); ++i) ASSERT_GT(s->frames[i].time_s, s->frames[i - 1].time_s);
  EXPECT_FALSE(s->meta_value("segment").empty());
}

TEST(RealData, EveryUtkinectFileConverts) {
  ENGINE_REQUIRE_DATA(dir, "utkinect_action3d/joints");
  for (const auto& p : files_with_ext(dir, ".txt")) EXPECT_TRUE(assets::utkinect_load(p)) << p;
}

TEST(RealData, MsrAction3dConfidenceAndLabels) {
  ENGINE_REQUIRE_DATA(dir, "msr_action3d/skeleton3D");
  auto s = assets::msr3d_load(dir / "a01_s01_e01_skeleton3D.txt");
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->meta_value("label"), "wave");
  const auto& f0 = s->frames[0];
  EXPECT_NEAR(f0[anim::BodyJoint::left_shoulder].x, -0.371736f, 1e-5f);  // line 1 of the file
  EXPECT_NEAR(f0[anim::BodyJoint::right_shoulder].x, -0.014095f, 1e-5f); // line 2
  // line 3 has confidence 0 but a position (MSR's inferred joints): kept as inferred, as NiTE's 0.5
  EXPECT_FLOAT_EQ(f0.conf(anim::BodyJoint::neck), 0.5f);
  EXPECT_NEAR(f0[anim::BodyJoint::neck].x, -0.190055f, 1e-5f);
  EXPECT_NEAR(f0[anim::BodyJoint::neck].z, 2.581967f, 1e-5f);
  auto zero = assets::msr3d_load(dir / "a13_s09_e02_skeleton3D.txt");
  ASSERT_FALSE(zero);
  EXPECT_NE(zero.error().message.find("zero"), std::string::npos);
  int ok = 0;
  for (const auto& p : files_with_ext(dir, ".txt")) ok += assets::msr3d_load(p).has_value();
  EXPECT_GE(ok, 560);
}

TEST(RealData, Msrc12TagsAndEmptyRows) {
  ENGINE_REQUIRE_DATA(dir, "msrc12_kinect_gestures/data");
  for (const auto& p : files_with_ext(dir, ".csv")) {
    SCOPED_TRACE(p.string());
    auto s = assets::msrc12_load(p);
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_FALSE(s->meta_value("label").empty());
    int tags = 0;
    for (const auto& [k, v] : s->meta) {
      if (k != "tag") continue;
      ++tags;
      double t = std::stod(v);
      EXPECT_GE(t, -1.0);
      EXPECT_LE(t, s->frames.back().time_s + 1.0);
    }
    EXPECT_GE(tags, 2);
  }
}

TEST(RealData, VrmHumanoidsMapOntoTheBody) {
  ENGINE_REQUIRE_DATA(dir, "gltf_humanoids/vrm_samples");
  int files = 0;
  for (auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".vrm") continue;
    SCOPED_TRACE(e.path().string());
    auto s = assets::gltf_load_skeleton(e.path());
    ASSERT_TRUE(s) << s.error().message;
    auto m = anim::body_map_auto(*s);
    ASSERT_TRUE(m) << m.error().message;
    // left is left: the VRM rest pose faces +z, so the performer's left shoulder has the larger x
    auto g = anim::global_positions(*s, anim::Pose::rest(*s));
    EXPECT_GT(g[std::size_t(m->sources[std::size_t(anim::BodyJoint::left_shoulder)].joint)].x,
              g[std::size_t(m->sources[std::size_t(anim::BodyJoint::right_shoulder)].joint)].x);
    ++files;
  }
  EXPECT_EQ(files, 2);
}
