#include <engine/anim/clip.hpp>
#include <engine/assets/gltf_model.hpp>
#include <engine/assets/kinect_datasets.hpp>
#include <engine/assets/labels.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/core/fs.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

using namespace engine;

TEST(Labels, QuotedFieldsAndRelativePaths) {
  auto dir = test::temp_dir();
  ASSERT_TRUE(core::write_file_atomic(dir / "labels.csv",
                                      "file,subject,description,class\r\na.bvh,1,\"jump, balance\",jump\nsub/b.bvh,2,\"say \"\"hi\"\"\",wave\n"));
  auto rows = assets::labels_load(dir / "labels.csv");
  ASSERT_TRUE(rows) << rows.error().message;
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_EQ((*rows)[0].columns.at("description"), "jump, balance");
  EXPECT_EQ((*rows)[1].columns.at("description"), "say \"hi\"");
  EXPECT_EQ((*rows)[1].file, dir / "sub/b.bvh");
  EXPECT_EQ((*rows)[1].label, "wave");
}

TEST(Labels, Errors) {
  auto dir = test::temp_dir();
  ASSERT_TRUE(core::write_file_atomic(dir / "a.csv", "file,label\nx,y\n"));
  EXPECT_FALSE(assets::labels_load(dir / "a.csv"));
  ASSERT_TRUE(core::write_file_atomic(dir / "b.csv", "file,class\n\"x,y\n"));
  auto r = assets::labels_load(dir / "b.csv");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("unterminated"), std::string::npos);
}

TEST(DeepMimic, MalformedFiles) {
  auto dir = test::temp_dir();
  std::filesystem::create_directories(dir / "characters");
  std::filesystem::create_directories(dir / "motions");
  ASSERT_TRUE(core::write_file_atomic(dir / "motions/m.txt", "{\"Frames\": [[0.1, 1, 2]]}"));
  auto no_char = assets::deepmimic_load(dir / "motions/m.txt");
  ASSERT_FALSE(no_char);
  EXPECT_NE(no_char.error().message.find("character"), std::string::npos);
  ASSERT_TRUE(core::write_file_atomic(dir / "characters/humanoid3d.txt", "{not json"));
  auto bad_char = assets::deepmimic_load(dir / "motions/m.txt");
  ASSERT_FALSE(bad_char);
  EXPECT_NE(bad_char.error().message.find("JSON"), std::string::npos);
}

TEST(Gltf, MalformedFilesAreRejected) {
  auto dir = test::temp_dir();
  ASSERT_TRUE(core::write_file_atomic(dir / "bad.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [{\"children\": [5]}]}"));
  auto r = assets::gltf_load_animations(dir / "bad.gltf");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("bad.gltf"), std::string::npos);
  ASSERT_TRUE(core::write_file_atomic(dir / "trunc.glb", std::string("glTF\x02\0\0\0", 8)));
  EXPECT_FALSE(assets::gltf_load_animations(dir / "trunc.glb"));
  ASSERT_TRUE(core::write_file_atomic(dir / "empty.gltf", ""));
  EXPECT_FALSE(assets::gltf_load_animations(dir / "empty.gltf"));
}

TEST(GltfModel, MalformedFilesAreRejected) {
  auto dir = test::temp_dir();
  // an index past the vertex count, and a JOINTS_0 accessor that reads past its buffer
  const char* bad_index = R"({"asset":{"version":"2.0"},
    "buffers":[{"byteLength":48,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAEAAAADAAAA"}],
    "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":12}],
    "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
                 {"bufferView":1,"componentType":5125,"count":3,"type":"SCALAR"}],
    "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
    "nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]})";
  ASSERT_TRUE(core::write_file_atomic(dir / "index.gltf", bad_index));
  auto r = assets::gltf_load_model(dir / "index.gltf");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("out of range"), std::string::npos) << r.error().message;
  ASSERT_TRUE(core::write_file_atomic(dir / "garbage.glb", "this is not a glb"));
  EXPECT_FALSE(assets::gltf_load_model(dir / "garbage.glb"));
  EXPECT_FALSE(assets::gltf_load_model(dir / "missing.glb"));
}

TEST(GltfModel, DefaultCharacterLoads) {
  auto m = assets::gltf_load_model(test::source_dir() / "assets" / "characters" / "humanoid.glb");
  ASSERT_TRUE(m) << m.error().message;
  ASSERT_EQ(m->skins.size(), 1u);
  EXPECT_EQ(m->skins[0].joints.size(), 21u);
  EXPECT_GE(assets::model_find_animation(*m, "walk"), 0);
  // standard bone names, so the humanoid mapping finds it
  bool has_left_arm = false;
  for (const auto& n : m->nodes) has_left_arm = has_left_arm || n.name == "LeftArm";
  EXPECT_TRUE(has_left_arm);
}

TEST(KinectDatasets, MalformedFiles) {
  auto dir = test::temp_dir();
  ASSERT_TRUE(core::write_file_atomic(dir / "joints_s01_e01.txt", "10 1 2 3\n"));
  auto u = assets::utkinect_load(dir / "joints_s01_e01.txt");
  ASSERT_FALSE(u);
  EXPECT_NE(u.error().message.find("joints_s01_e01.txt:1"), std::string::npos);
  ASSERT_TRUE(core::write_file_atomic(dir / "a_skeleton3D.txt", "1 2 3 0.5\n1 2 x 1\n"));
  auto m = assets::msr3d_load(dir / "a_skeleton3D.txt");
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find(":2:"), std::string::npos);
  ASSERT_TRUE(core::write_file_atomic(dir / "g.csv", ""));
  EXPECT_FALSE(assets::msrc12_load(dir / "g.csv"));
  EXPECT_EQ(assets::kinect_dataset_detect(dir / "joints_s01_e01.txt"), assets::KinectDataset::utkinect);
}

TEST(MotionLoad, UnknownFormatIsAnError) {
  auto dir = test::temp_dir();
  ASSERT_TRUE(core::write_file_atomic(dir / "x.xyz", "hello"));
  auto r = assets::motion_load(dir / "x.xyz");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, core::ErrorCode::unsupported);
}

TEST(GltfModel, AnimationWrittenIntoACharacterReadsBack) {
  auto character = test::source_dir() / "assets" / "characters" / "humanoid.glb";
  auto clips = assets::gltf_load_animations(character).value();
  anim::Clip clip = clips.front();  // "walk", on the character's own node skeleton
  clip.name = "walk_copy";
  auto out = test::temp_dir() / "with_anim.glb";
  ASSERT_TRUE(assets::gltf_write_with_animation(character, clip, "walk_copy", out));
  auto m = assets::gltf_load_model(out);
  ASSERT_TRUE(m) << m.error().message;
  int a = assets::model_find_animation(*m, "walk_copy");
  ASSERT_GE(a, 0);
  // the written animation's pose equals the clip's at a key time
  auto nodes = assets::model_pose(*m, a, float(10.0 / clip.fps));
  int spine = -1;
  for (std::size_t n = 0; n < nodes.size(); ++n)
    if (nodes[n].name == "LeftForeArm") spine = int(n);
  ASSERT_GE(spine, 0);
  glm::quat want = clip.local_rotations(10, std::size_t(clip.skeleton.find("LeftForeArm")));
  EXPECT_GT(std::abs(glm::dot(nodes[std::size_t(spine)].rotation, want)), 1.0f - 1e-5f);
  EXPECT_FALSE(assets::gltf_write_with_animation(test::source_dir() / "README.md", clip, "x", out));
}
