#include <engine/anim/body_map.hpp>
#include <engine/anim/clip.hpp>
#include <engine/assets/body_stream_io.hpp>
#include <engine/assets/bvh.hpp>
#include <engine/assets/gltf_model.hpp>
#include <engine/assets/input_formats.hpp>
#include <engine/assets/kinect_datasets.hpp>
#include <engine/assets/labels.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/core/fs.hpp>

#include "test_support.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <limits>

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

// found by a hostile-input sweep (2026-12-25): a spreadsheet's byte-order mark hid the header, a
// space after a comma made a file name match nothing, and an empty class or a repeated column
// was taken as it came
TEST(Labels, ByteOrderMarkSpacesEmptyClassAndRepeatedColumns) {
  auto dir = test::temp_dir();
  ASSERT_TRUE(core::write_file_atomic(dir / "bom.csv", "\xEF\xBB\xBF" "file,class\na.bvh , walk \n"));
  auto rows = assets::labels_load(dir / "bom.csv");
  ASSERT_TRUE(rows) << rows.error().message;
  ASSERT_EQ(rows->size(), 1u);
  EXPECT_EQ((*rows)[0].file, dir / "a.bvh");
  EXPECT_EQ((*rows)[0].label, "walk");
  struct Case {
    std::string text, says;
  };
  const std::vector<Case> cases = {
      {"file,class\na.bvh,walk\nb.bvh,\n", "c.csv:3: 'b.bvh' has an empty class"},
      {"file,class\na.bvh,walk\n ,walk\n", "c.csv:3: empty file name"},
      {"file,class,class\na.bvh,walk,run\n", "c.csv:1: column 'class' appears twice"},
  };
  for (const auto& c : cases) {
    ASSERT_TRUE(core::write_file_atomic(dir / "c.csv", c.text));
    auto r = assets::labels_load(dir / "c.csv");
    ASSERT_FALSE(r) << "accepted: " << c.says;
    EXPECT_NE(r.error().message.find(c.says), std::string::npos) << r.error().message;
  }
  // a labels.csv beside a recording that cannot be read is an error, not a recording without labels
  ASSERT_TRUE(core::write_file_atomic(dir / "labels.csv", "file,class,class\na.bvh,walk,run\n"));
  auto near = assets::labels_for_file(dir / "a.bvh");
  ASSERT_FALSE(near);
  EXPECT_NE(near.error().message.find("labels.csv:1: column 'class' appears twice"), std::string::npos) << near.error().message;
  // a recording of several actions has a row for each
  ASSERT_TRUE(core::write_file_atomic(dir / "labels.csv", "file,class\na.bvh,walk\na.bvh,sit\nb.bvh,run\n"));
  auto several = assets::labels_for_file(dir / "a.bvh");
  ASSERT_TRUE(several) << several.error().message;
  EXPECT_EQ(several->size(), 2u);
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
  // found by a hostile-input sweep (2026-12-25): an MSR confidence of nan passed as "inferred"
  // (0.5), a confidence out of range was reported without its line, and an MSRC-12 tracking
  // value of -5 or 1e30 counted as tracked
  std::string msr;
  for (int j = 0; j < 20; ++j) msr += j == 6 ? "0.1 0.2 2.5 nan\n" : "0.1 0.2 2.5 1\n";
  ASSERT_TRUE(core::write_file_atomic(dir / "b_skeleton3D.txt", msr));
  auto nan_conf = assets::msr3d_load(dir / "b_skeleton3D.txt");
  ASSERT_FALSE(nan_conf);
  EXPECT_NE(nan_conf.error().message.find("b_skeleton3D.txt:7: confidence nan outside [0, 1]"), std::string::npos)
      << nan_conf.error().message;
  ASSERT_TRUE(core::write_file_atomic(dir / "c_skeleton3D.txt", "0.1 0.2 2.5 1\n0.1 0.2 2.5 2\n"));
  auto two = assets::msr3d_load(dir / "c_skeleton3D.txt");
  ASSERT_FALSE(two);
  EXPECT_NE(two.error().message.find("c_skeleton3D.txt:2: confidence 2 outside [0, 1]"), std::string::npos) << two.error().message;
  std::string row = "1000";
  for (int j = 0; j < 20; ++j) row += j == 4 ? " 0.1 0.2 2.5 -5" : " 0.1 0.2 2.5 1";
  ASSERT_TRUE(core::write_file_atomic(dir / "h.csv", row + "\n"));
  auto w = assets::msrc12_load(dir / "h.csv");
  ASSERT_FALSE(w);
  EXPECT_NE(w.error().message.find("h.csv:1: joint 5's tracking value -5 outside [0, 1]"), std::string::npos) << w.error().message;
}

// What `mosearch query` and the demos' --stream read: each dataset's file as that dataset (MSR
// only as .txt, MSRC-12 by its first line), anything else as a body stream.
TEST(KinectDatasets, SkeletonRecordingsAreReadByWhatTheyAre) {
  const auto dir = test::temp_dir();
  auto numbers = [](int n, double base) {
    std::string row;
    for (int i = 0; i < n; ++i) row += fmt::format(" {:.3f}", base + 0.01 * i);
    return row;
  };
  std::string utk, msrc, msr;
  for (int f = 0; f < 3; ++f) {
    utk += std::to_string(f + 1) + numbers(60, 0.1 * f) + "\n";  // frame, then 20 joints' x y z
    msrc += std::to_string(f * 33333);  // microseconds, then 20 joints' x y z w
    for (int j = 0; j < 20; ++j) msrc += fmt::format(" {:.3f} {:.3f} {:.3f} 1", 0.01 * j, 0.05 * j, 2.0 + 0.001 * f);
    msrc += "\n";
    for (int j = 0; j < 20; ++j) msr += fmt::format("{:.3f} {:.3f} {:.3f} 1\n", 0.01 * j, 0.05 * j, 2.0);
  }
  ASSERT_TRUE(core::write_file_atomic(dir / "joints_s01_e01.txt", utk));
  ASSERT_TRUE(core::write_file_atomic(dir / "P1_1_1_p01.csv", msrc));
  ASSERT_TRUE(core::write_file_atomic(dir / "a01_s01_e01_skeleton3D.txt", msr));
  struct Case {
    const char* file;
    const char* source;
  };
  // renamed, or never named as the dataset names them: read by their first line (found by a
  // hostile-input sweep, 2026-12-25: joints_walk.txt was read as a body stream, "missing column 'time'")
  ASSERT_TRUE(core::write_file_atomic(dir / "Joints_walk.TXT", "\n" + utk));
  ASSERT_TRUE(core::write_file_atomic(dir / "take_2.txt", msr));
  ASSERT_TRUE(core::write_file_atomic(dir / "gesture.csv", msrc));
  for (const auto& c : {Case{"joints_s01_e01.txt", "utkinect"}, Case{"P1_1_1_p01.csv", "msrc12"}, Case{"a01_s01_e01_skeleton3D.txt", "msr_action3d"},
                        Case{"Joints_walk.TXT", "utkinect"}, Case{"take_2.txt", "msr_action3d"}, Case{"gesture.csv", "msrc12"}}) {
    auto s = assets::skeleton_recording_load(dir / c.file);
    ASSERT_TRUE(s) << c.file << ": " << s.error().message;
    EXPECT_EQ(s->meta_value("source"), c.source) << c.file;
    EXPECT_EQ(s->frames.size(), 3u) << c.file;
  }
  // a body stream, whatever its name says
  anim::BodyStream own;
  for (int f = 0; f < 4; ++f) {
    anim::BodyFrame bf;
    bf.time_s = f / 30.0;
    for (std::size_t j = 0; j < anim::kBodyJoints; ++j) bf.positions[j] = glm::vec3(0.1f * float(j), 1.0f, 2.0f), bf.confidence[j] = 1.0f;
    own.frames.push_back(bf);
  }
  for (const char* name : {"my_skeleton.csv", "take.csv"}) {
    ASSERT_TRUE(assets::body_stream_save(dir / name, own));
    auto s = assets::skeleton_recording_load(dir / name);
    ASSERT_TRUE(s) << name << ": " << s.error().message;
    EXPECT_EQ(s->frames.size(), 4u) << name;
    EXPECT_EQ(s->meta_value("source"), "") << name;
  }
  EXPECT_FALSE(assets::kinect_dataset_detect(dir / "my_skeleton.csv"));
  ASSERT_TRUE(core::write_file_atomic(dir / "notes.txt", "walk 1 2 3\n"));  // words and numbers: no dataset's
  EXPECT_FALSE(assets::kinect_dataset_detect(dir / "notes.txt"));
  auto missing = assets::skeleton_recording_load(dir / "nowhere.csv");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("nowhere.csv"), std::string::npos) << missing.error().message;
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

// found by a hostile-input sweep (2026-12-25): `mosearch export` wrote a GLB around a character
// whose skin names a node that is not there, and the viewer then refused the file it wrote
TEST(GltfModel, AnAnimationIsNotWrittenIntoACharacterTheRendererRefuses) {
  auto character = test::source_dir() / "assets" / "characters" / "humanoid.glb";
  const std::string glb = core::read_file(character).value();
  std::uint32_t json_len = 0;
  std::memcpy(&json_len, glb.data() + 12, 4);
  auto j = nlohmann::json::parse(glb.substr(20, json_len));
  j["skins"][0]["joints"][0] = 500;
  std::string text = j.dump();
  while (text.size() % 4) text += ' ';
  std::string bin = glb.substr(20 + json_len);  // the BIN chunk, header and all
  auto u32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  std::string broken = "glTF" + u32(2) + u32(std::uint32_t(12 + 8 + text.size() + bin.size())) + u32(std::uint32_t(text.size())) +
                       u32(0x4E4F534Au) + text + bin;
  const auto dir = test::temp_dir();
  ASSERT_TRUE(core::write_file_atomic(dir / "broken.glb", broken));
  ASSERT_FALSE(assets::gltf_load_model(dir / "broken.glb"));  // the renderer's loader refuses it
  auto clip = assets::gltf_load_animations(character).value().front();
  auto st = assets::gltf_write_with_animation(dir / "broken.glb", clip, "walk", dir / "out.glb");
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("broken.glb"), std::string::npos) << st.error().message;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.glb"));
  // and a file that is no glTF at all says so, not what the JSON parser made of its first byte
  auto bvh = assets::gltf_load_model(test::source_dir() / "assets" / "motion" / "clips" / "p1_walk.bvh");
  ASSERT_FALSE(bvh);
  EXPECT_NE(bvh.error().message.find("p1_walk.bvh: not a glTF file (neither a GLB nor a JSON object; it begins 'HIERARCHY')"),
            std::string::npos)
      << bvh.error().message;
}

// ---- found while fuzzing the importers (docs/RELIABILITY.md, "Fuzzing") ---------------------------

namespace {

void expect_clear_error(const core::Error& e, const std::string& file) {
  EXPECT_EQ(e.message.rfind(file + ":", 0), 0u) << e.message;
  EXPECT_LE(e.message.size(), 400u) << e.message;
  for (char c : e.message) EXPECT_GE(static_cast<unsigned char>(c), 0x20) << e.message;
}

std::string base64(const void* data, std::size_t n) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  for (std::size_t i = 0; i < n; i += 3) {
    unsigned v = unsigned(p[i]) << 16 | (i + 1 < n ? unsigned(p[i + 1]) << 8 : 0u) | (i + 2 < n ? p[i + 2] : 0u);
    out += k[v >> 18 & 63];
    out += k[v >> 12 & 63];
    out += i + 1 < n ? k[v >> 6 & 63] : '=';
    out += i + 2 < n ? k[v & 63] : '=';
  }
  return out;
}

// One node animated by a translation sampler with one key at `key_time` (the buffer: the time, then the vec3).
std::string gltf_one_key(float key_time, const std::string& nodes = R"([{"name":"a"}])", int target = 0) {
  float data[4] = {key_time, 1, 2, 3};
  return R"({"asset":{"version":"2.0"},"nodes":)" + nodes +
         R"(,"buffers":[{"byteLength":16,"uri":"data:application/octet-stream;base64,)" + base64(data, 16) +
         R"("}],"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":16}],
    "accessors":[{"bufferView":0,"componentType":5126,"count":1,"type":"SCALAR"},
                 {"bufferView":0,"byteOffset":4,"componentType":5126,"count":1,"type":"VEC3"}],
    "animations":[{"samplers":[{"input":0,"output":1}],"channels":[{"sampler":0,"target":{"node":)" +
         std::to_string(target) + R"(,"path":"translation"}}]}]})";
}

// A triangle whose POSITION accessor is `position` (over a 36-byte buffer of three vec3s).
std::string gltf_triangle(const std::string& position, const std::string& extra_accessors = "",
                          const std::string& primitive_extra = "", const std::string& node = R"({"mesh":0})") {
  float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  return R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,)" +
         base64(v, 36) + R"("}],"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36}],"accessors":[)" + position +
         extra_accessors + R"(],"meshes":[{"primitives":[{"attributes":{"POSITION":0})" + primitive_extra +
         R"(}]}],"nodes":[)" + node + R"(],"scenes":[{"nodes":[0]}]})";
}

const char* kVec3 = R"({"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"})";

// DeepMimic's humanoid: the joints the motion layout names (8 spherical, 4 revolute).
const char* kDmCharacter = R"({"Skeleton": {"Joints": [
  {"Name": "root", "Parent": -1, "AttachX": 0, "AttachY": 0, "AttachZ": 0},
  {"Name": "chest", "Parent": 0, "AttachX": 0, "AttachY": 0.2, "AttachZ": 0},
  {"Name": "neck", "Parent": 1, "AttachX": 0, "AttachY": 0.2, "AttachZ": 0},
  {"Name": "right_hip", "Parent": 0, "AttachX": 0, "AttachY": 0, "AttachZ": 0.1},
  {"Name": "right_knee", "Parent": 3, "AttachX": 0, "AttachY": -0.4, "AttachZ": 0, "Type": "revolute"},
  {"Name": "right_ankle", "Parent": 4, "AttachX": 0, "AttachY": -0.4, "AttachZ": 0},
  {"Name": "right_shoulder", "Parent": 1, "AttachX": 0, "AttachY": 0.2, "AttachZ": 0.2},
  {"Name": "right_elbow", "Parent": 6, "AttachX": 0, "AttachY": -0.3, "AttachZ": 0, "Type": "revolute"},
  {"Name": "left_hip", "Parent": 0, "AttachX": 0, "AttachY": 0, "AttachZ": -0.1},
  {"Name": "left_knee", "Parent": 8, "AttachX": 0, "AttachY": -0.4, "AttachZ": 0, "Type": "revolute"},
  {"Name": "left_ankle", "Parent": 9, "AttachX": 0, "AttachY": -0.4, "AttachZ": 0},
  {"Name": "left_shoulder", "Parent": 1, "AttachX": 0, "AttachY": 0.2, "AttachZ": -0.2},
  {"Name": "left_elbow", "Parent": 11, "AttachX": 0, "AttachY": -0.3, "AttachZ": 0, "Type": "revolute"}]}})";

// A keyframe of 44 numbers lasting `duration` seconds.
std::string dm_frame(const std::string& duration) {
  std::string f = "[" + duration + ", 0, 1, 0, 1, 0, 0, 0";
  for (int i = 0; i < 8; ++i) f += ", 1, 0, 0, 0";
  for (int i = 0; i < 4; ++i) f += ", 0.5";
  return f + "]";
}

}  // namespace

TEST(GltfFuzz, AccessorCountBeyondItsBufferIsRefusedBeforeAllocating) {
  // count 10^9 over 36 bytes: the reader allocated 12 GB before checking the bounds
  auto r = assets::gltf_parse_model(gltf_triangle(R"({"bufferView":0,"componentType":5126,"count":1000000000,"type":"VEC3"})"),
                                    "count.gltf", {});
  ASSERT_FALSE(r);
  expect_clear_error(r.error(), "count.gltf");
  EXPECT_NE(r.error().message.find("accessors[0] reads past the end of its bufferView"), std::string::npos) << r.error().message;
  auto unbacked = assets::gltf_parse_model(gltf_triangle(R"({"componentType":5126,"count":1000000000,"type":"VEC3"})"),
                                           "zeros.gltf", {});
  ASSERT_FALSE(unbacked);
  EXPECT_NE(unbacked.error().message.find("accessors[0] has no bufferView and count 1000000000"), std::string::npos)
      << unbacked.error().message;
  // a byteOffset past the view: the sum start + count * stride used to wrap
  auto offset = assets::gltf_parse_model(
      gltf_triangle(R"({"bufferView":0,"byteOffset":4000000000,"componentType":5126,"count":3,"type":"VEC3"})"), "offset.gltf", {});
  ASSERT_FALSE(offset);
  expect_clear_error(offset.error(), "offset.gltf");
  ASSERT_TRUE(assets::gltf_parse_model(gltf_triangle(kVec3), "ok.gltf", {}));
}

TEST(GltfFuzz, IndicesAndJointsMustBeUnsignedIntegers) {
  // float indices (-1, 1e20) were converted to uint32 unchecked (undefined behaviour)
  auto r = assets::gltf_parse_model(gltf_triangle(kVec3, R"(,{"bufferView":0,"componentType":5126,"count":3,"type":"SCALAR"})",
                                                  R"(,"indices":1)"),
                                    "findex.gltf", {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("findex.gltf: accessors[1] must hold unsigned integers"), std::string::npos) << r.error().message;
}

TEST(GltfFuzz, SkinnedMeshWithoutASkinIsAnError) {
  // JOINTS_0 on a node without a skin: model_bounds read an empty joint palette
  auto r = assets::gltf_parse_model(
      gltf_triangle(kVec3,
                    R"(,{"bufferView":0,"componentType":5121,"count":3,"type":"VEC4"},)"
                    R"({"bufferView":0,"componentType":5121,"normalized":true,"count":3,"type":"VEC4"})",
                    R"(,"attributes":{"POSITION":0,"JOINTS_0":1,"WEIGHTS_0":2})"),
      "noskin.gltf", {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("noskin.gltf: node 'node0' draws skinned mesh 0 without a skin"), std::string::npos)
      << r.error().message;
}

// The fuzzer's two slowest glTF units (2026-12-22): one key time of hours (48,105 s) under a
// declared `max` of 0, so the animation was resampled over that whole span. A key outside the
// [min, max] its input accessor declares (glTF requires both) is now refused before sampling; a
// file that declares no bounds is read as before, and a bound printed to fewer digits than the
// float it rounds is allowed for. (A conformance check, not a cost bound: a file that declares
// honest bounds of hours is sampled, within kMaxClipJointFrames.)
TEST(GltfFuzz, KeyTimesPastTheirAccessorsDeclaredBoundsAreRefusedBeforeSampling) {
  auto declared = [](float key, const std::string& bounds) {
    std::string t = gltf_one_key(key);
    const std::string plain = R"("count":1,"type":"SCALAR"})";
    const auto at = t.find(plain);
    if (at == std::string::npos) {
      ADD_FAILURE() << "gltf_one_key no longer writes " << plain;
      return t;
    }
    return t.replace(at, plain.size(), R"("count":1,"type":"SCALAR",)" + bounds + "}");
  };
  for (auto* parse : {+[](const std::string& t) { return bool(assets::gltf_parse_animations(t, "k.gltf", {})); },
                      +[](const std::string& t) { return bool(assets::gltf_parse_model(t, "k.gltf", {})); }}) {
    EXPECT_TRUE(parse(declared(2.0f, R"("min":[2.0],"max":[2.0])")));
    EXPECT_TRUE(parse(declared(2.0f, R"("min":[0],"max":[2.00001])")));
    EXPECT_TRUE(parse(declared(2.0001f, R"("min":[2],"max":[2])")));  // printed to fewer digits than stored
    EXPECT_TRUE(parse(declared(4.1666665f, R"("min":[0],"max":[4.166])")));  // 125/30 s, rounded down to 3 decimals
    EXPECT_FALSE(parse(declared(900.0f, R"("min":[0],"max":[4.5])")));
    EXPECT_FALSE(parse(declared(-3.0f, R"("min":[0],"max":[4.5])")));
  }
  auto past = assets::gltf_parse_animations(declared(900.0f, R"("min":[0],"max":[4.5])"), "keys.gltf", {});
  ASSERT_FALSE(past);
  EXPECT_NE(past.error().message.find("keys.gltf: animations[0].samplers[0]: key time 900 is past accessors[0].max (4.5)"),
            std::string::npos)
      << past.error().message;
  auto before = assets::gltf_parse_model(declared(-3.0f, R"("min":[0],"max":[4.5])"), "keys.gltf", {});
  ASSERT_FALSE(before);
  EXPECT_NE(before.error().message.find("keys.gltf: animations[0].samplers[0]: key time -3 is before accessors[0].min (0)"),
            std::string::npos)
      << before.error().message;
  // no declared bounds: read as before (the key at 2 s gives 61 frames at 30 fps)
  auto plain = assets::gltf_parse_animations(gltf_one_key(2.0f), "keys.gltf", {});
  ASSERT_TRUE(plain) << plain.error().message;
  EXPECT_EQ(plain->front().frames(), 61u);
}

TEST(GltfFuzz, DeeplyNestedJsonIsAnErrorNotAStackOverflow) {
  std::string deep = R"({"asset":{"version":"2.0"},"extras":)" + std::string(100000, '[') + std::string(100000, ']') + "}";
  for (auto* r : {&deep}) {
    auto model = assets::gltf_parse_model(*r, "deep.gltf", {});
    ASSERT_FALSE(model);
    EXPECT_NE(model.error().message.find("deep.gltf:1: JSON nested more than 128 deep"), std::string::npos) << model.error().message;
    auto clips = assets::gltf_parse_animations(*r, "deep.gltf", {});
    ASSERT_FALSE(clips);
  }
  // brackets inside strings do not count
  std::string in_string = gltf_one_key(0.5f);
  in_string.insert(1, "\"x\": \"" + std::string(1000, '[') + "\",");
  EXPECT_TRUE(assets::gltf_parse_animations(in_string, "str.gltf", {}));
}

TEST(GltfFuzz, ExternalFilesOnlyFromInsideTheFilesFolder) {
  auto dir = test::temp_dir();
  std::filesystem::create_directories(dir / "model");
  float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  ASSERT_TRUE(core::write_file_atomic(dir / "outside.bin", std::string_view(reinterpret_cast<const char*>(v), 36)));
  ASSERT_TRUE(core::write_file_atomic(dir / "model" / "inside.bin", std::string_view(reinterpret_cast<const char*>(v), 36)));
  auto with_uri = [&](const std::string& uri) {
    std::string t = gltf_triangle(kVec3);
    auto a = t.find("data:"), b = t.find('"', a);
    return t.replace(a, b - a, uri);
  };
  ASSERT_TRUE(core::write_file_atomic(dir / "model" / "in.gltf", with_uri("inside.bin")));
  EXPECT_TRUE(assets::gltf_load_model(dir / "model" / "in.gltf"));
  for (const char* uri : {"../outside.bin", "%2E%2E/outside.bin", "/dev/zero", "/etc/passwd"}) {
    ASSERT_TRUE(core::write_file_atomic(dir / "model" / "out.gltf", with_uri(uri)));
    auto r = assets::gltf_load_model(dir / "model" / "out.gltf");
    ASSERT_FALSE(r) << uri;
    expect_clear_error(r.error(), (dir / "model" / "out.gltf").string());
  }
  // bytes with no folder read no file at all (not even one in the working directory)
  auto r = assets::gltf_parse_model(with_uri("inside.bin"), "mem.gltf", {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("mem.gltf: invalid glTF: File not found"), std::string::npos) << r.error().message;
}

TEST(GltfFuzz, KeyTimesThatAreNotFiniteOrFarOutOfRangeAreRefused) {
  // one NaN key read past the end of the times (upper_bound found no key); 1e30 s made
  // 3e31 frames (size_t of that is undefined, the resize unbounded)
  for (float t : {std::numeric_limits<float>::quiet_NaN(), 1e30f, std::numeric_limits<float>::infinity()}) {
    auto clips = assets::gltf_parse_animations(gltf_one_key(t), "keys.gltf", {});
    ASSERT_FALSE(clips) << t;
    EXPECT_NE(clips.error().message.find("keys.gltf: animations[0].samplers[0]: key time"), std::string::npos)
        << clips.error().message;
    auto model = assets::gltf_parse_model(gltf_one_key(t), "keys.gltf", {});
    if (!std::isfinite(t)) {
      EXPECT_FALSE(model) << t;
    }
  }
  auto ok = assets::gltf_parse_animations(gltf_one_key(2.0f), "keys.gltf", {});
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok->front().frames(), 61u);
  assets::GltfAnimOptions crazy;
  crazy.fps = 1e12;
  EXPECT_FALSE(assets::gltf_parse_animations(gltf_one_key(2.0f), "keys.gltf", {}, crazy));
}

TEST(GltfFuzz, NodeCycleWithoutARootIsAnError) {
  // every node a child of another: no root, so the skeleton was empty and the channel's joint -1
  auto r = assets::gltf_parse_animations(gltf_one_key(1.0f, R"([{"children":[1]},{"children":[0]}])"), "cycle.gltf", {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("cycle.gltf: node hierarchy has a cycle"), std::string::npos) << r.error().message;
}

TEST(GltfFuzz, NodeChainsAreReadWithoutRecursion) {
  auto chain = [](int n) {
    std::string nodes = "[";
    for (int i = 0; i < n; ++i) nodes += std::string(i ? "," : "") + R"({"name":"n)" + std::to_string(i) + "\"" +
                                         (i + 1 < n ? R"(,"children":[)" + std::to_string(i + 1) + "]" : "") + "}";
    return nodes + "]";
  };
  // a skeleton deeper than kMaxJointDepth is an error; a model draws any depth
  auto deep = assets::gltf_parse_animations(gltf_one_key(1.0f, chain(300)), "chain.gltf", {});
  ASSERT_FALSE(deep);
  EXPECT_NE(deep.error().message.find("chain.gltf: nodes[256] is nested more than 256 deep"), std::string::npos)
      << deep.error().message;
  auto model = assets::gltf_parse_model(gltf_one_key(1.0f, chain(20000)), "chain.gltf", {});
  ASSERT_TRUE(model) << model.error().message;
  EXPECT_EQ(model->nodes.size(), 20000u);
  EXPECT_EQ(model->nodes.back().parent, 19998);
}

TEST(DeepMimicFuzz, ParentAndSizesOutOfRangeAreRefused) {
  const std::string motion = "{\"Frames\": [" + dm_frame("0.5") + ", " + dm_frame("0") + "]}";
  auto ok = assets::deepmimic_parse(motion, "m.txt", kDmCharacter, "c.txt", 30.0);
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok->frames(), 16u);
  // get<int>() of 1e30 was an undefined float-to-int conversion
  std::string bad_parent = kDmCharacter;
  bad_parent.replace(bad_parent.find("\"Parent\": 3"), 11, "\"Parent\": 1e30");
  auto p = assets::deepmimic_parse(motion, "m.txt", bad_parent, "c.txt");
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("c.txt: Skeleton.Joints[4].Parent must be -1 or a joint index, found 1e+30"), std::string::npos)
      << p.error().message;
  // a keyframe lasting 1e300 s made floor(1e300 * fps) frames (undefined conversion, unbounded resize)
  auto huge = assets::deepmimic_parse("{\"Frames\": [" + dm_frame("1e300") + ", " + dm_frame("0") + "]}", "m.txt",
                                      kDmCharacter, "c.txt");
  ASSERT_FALSE(huge);
  EXPECT_NE(huge.error().message.find("m.txt: Frames[0]: a value is not a number of at most 1e6: 1e+300"), std::string::npos)
      << huge.error().message;
  auto long_motion = assets::deepmimic_parse("{\"Frames\": [" + dm_frame("1e5") + ", " + dm_frame("0") + "]}", "m.txt",
                                             kDmCharacter, "c.txt");
  ASSERT_FALSE(long_motion);
  EXPECT_NE(long_motion.error().message.find("m.txt: Frames[0]: the keyframes last over 86400 s"), std::string::npos)
      << long_motion.error().message;
  EXPECT_FALSE(assets::deepmimic_parse(motion, "m.txt", kDmCharacter, "c.txt", -30.0));
  std::string deep = "{\"Frames\": " + std::string(50000, '[') + std::string(50000, ']') + "}";
  auto d = assets::deepmimic_parse(deep, "deep.txt", kDmCharacter, "c.txt");
  ASSERT_FALSE(d);
  EXPECT_NE(d.error().message.find("deep.txt:1: JSON nested more than 128 deep"), std::string::npos) << d.error().message;
}

TEST(LabelsFuzz, ErrorsNameTheLineAndNamesArePrintable) {
  // a quoted field over two lines: the bad row after it is on line 4, not row 3
  auto r = assets::labels_parse("file,class\na.bvh,\"two\nlines\"\nb.bvh,x,extra\n", "dir/labels.csv");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("dir/labels.csv:4: expected 2 fields, found 3"), std::string::npos) << r.error().message;
  auto latin1 = assets::labels_parse("file,class\na.bvh,saut\xe9\n", "dir/labels.csv");
  ASSERT_TRUE(latin1) << latin1.error().message;
  EXPECT_EQ(latin1->front().label, "saut\\xe9");
  EXPECT_EQ(latin1->front().line, 2);
  auto nul = assets::labels_parse(std::string("file,class\na\0b.bvh,x\n", 21), "dir/labels.csv");
  ASSERT_FALSE(nul);
  EXPECT_NE(nul.error().message.find("dir/labels.csv:2: file name 'a\\x00b.bvh' holds a NUL byte"), std::string::npos)
      << nul.error().message;
}

TEST(KinectFuzz, FrameNumbersOutOfRangeAndBinaryTokens) {
  // frame number 1e30 was converted to long unchecked (undefined behaviour)
  std::string row = "1e30";
  for (int i = 0; i < 60; ++i) row += " 0.5";
  auto u = assets::utkinect_parse(row + "\n", "joints_s01_e01.txt");
  ASSERT_FALSE(u);
  EXPECT_NE(u.error().message.find("joints_s01_e01.txt:1: bad frame number 1e+30"), std::string::npos) << u.error().message;
  auto m = assets::msr3d_parse("1 2 3 0.5\n1 2 \xff\xfe 1\n", "a_skeleton3D.txt");
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("a_skeleton3D.txt:2: '\\xff\\xfe' is not a number"), std::string::npos) << m.error().message;
  std::string csv = "0";
  for (int i = 0; i < 80; ++i) csv += " 1";
  auto s = assets::msrc12_parse(csv + "\n", "P1_1_1_p01.csv");
  ASSERT_TRUE(s) << s.error().message;
  auto tags = assets::msrc12_add_tags(*s, "XQPCTick;Tag\nabc;1\n", "P1_1_1_p01.tagstream");
  ASSERT_FALSE(tags);
  EXPECT_NE(tags.error().message.find("P1_1_1_p01.tagstream:2: bad tag tick 'abc'"), std::string::npos) << tags.error().message;
}

TEST(BodyMapFuzz, OffsetsAreStrictAndErrorsPrintable) {
  auto clip = assets::bvh_load(test::source_dir() / "assets" / "motion" / "clips" / "p1_walk.bvh").value();
  auto automatic = anim::body_map_auto(clip.skeleton).value();
  auto parse = [&](const std::string& text) { return anim::body_map_parse(text, "my.map", clip.skeleton, &automatic); };
  auto ok = parse("head = Head 0 0.1 0\r\n# comment\n");
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_FLOAT_EQ(ok->sources[std::size_t(anim::BodyJoint::head)].local_offset.y, 0.1f);
  struct Case {
    const char* text;
    const char* expect;
  };
  for (const Case& c : {Case{"head = Head 1 2\n", "my.map:1: offset needs three numbers"},
                        Case{"\nhead = Head nan 0 0\n", "my.map:2: offset value 'nan' is not a number"},
                        Case{"head = Head 1e39 0 0\n", "my.map:1: offset value '1e39'"},
                        Case{"head = Head 1 2 3 4\n", "my.map:1: offset needs three numbers"},
                        Case{"head neck = Head\n", "my.map:1: expected one body joint before '='"},
                        Case{"\xff\x01 = Head\n", "my.map:1: '\\xff\\x01' is not one of the 15 body joints"},
                        Case{"head = \xff\n", "my.map:1: skeleton has no joint '\\xff'"}}) {
    auto r = parse(c.text);
    ASSERT_FALSE(r) << c.text;
    EXPECT_NE(r.error().message.find(c.expect), std::string::npos) << r.error().message;
    expect_clear_error(r.error(), "my.map");
  }
}

TEST(GltfFuzz, TextureLargerThanTheLimitIsNotDecoded) {
  // a 33-byte PNG header claiming 20000 x 20000 grey pixels: stb accepts images up to 1 GiB decoded,
  // and the model keeps RGBA (1.6 GB for this one)
  std::string png = "\x89PNG\r\n\x1a\n";
  auto u32 = [&](std::uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) png += char((v >> s) & 0xff);
  };
  u32(13);
  png += "IHDR";
  u32(20000);
  u32(20000);
  png += std::string("\x08\x00\x00\x00\x00", 5);
  u32(0);  // CRC (stb does not check it)
  std::string t = gltf_triangle(kVec3);
  t.insert(t.size() - 1, R"(,"images":[{"uri":"data:image/png;base64,)" + base64(png.data(), png.size()) +
                             R"("}],"textures":[{"source":0}])");
  auto r = assets::gltf_parse_model(t, "big_texture.gltf", {});
  ASSERT_FALSE(r);
  expect_clear_error(r.error(), "big_texture.gltf");
  EXPECT_NE(r.error().message.find("images[0] is 20000x20000 pixels (more than 268435456)"), std::string::npos)
      << r.error().message;
  // animations do not decode images at all
  EXPECT_TRUE(assets::gltf_parse_animations(gltf_one_key(1.0f).insert(1, R"("images":[{"uri":"data:image/png;base64,)" +
                                                                              base64(png.data(), png.size()) + R"("}],)"),
                                            "big_texture.gltf", {}));
}

TEST(GltfFuzz, AnImagesBufferViewPastItsBufferIsRefusedBeforeDecoding) {
  // found by the gltf_model fuzzer's long run (2026-12-18): tinygltf hands an image's bufferView
  // to the decoder as &buffer.data[byteOffset] with byteLength bytes and never checks them against
  // the buffer, so a buffer that says fewer bytes than its views reach made stb read past it (a
  // heap overflow under ASan). The view must lie inside the buffer.
  const std::string png = "\x89PNG\r\n\x1a\n";
  // the image's own buffer of 8 bytes and a view reaching past it, after the triangle's
  const std::string views = R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36}])";
  for (const char* view : {R"({"buffer":1,"byteOffset":0,"byteLength":4096})", R"({"buffer":1,"byteOffset":4000,"byteLength":8})"}) {
    std::string t = gltf_triangle(kVec3);
    const auto at = t.find("}]," + views);
    ASSERT_NE(at, std::string::npos);
    t.replace(at, 3 + views.size(),
              R"(},{"byteLength":8,"uri":"data:application/octet-stream;base64,)" + base64(png.data(), png.size()) +
                  R"("}],"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},)" + view + "]");
    t.insert(t.size() - 1, R"(,"images":[{"bufferView":1,"mimeType":"image/png"}],"textures":[{"source":0}])");
    auto r = assets::gltf_parse_model(t, "short_buffer.gltf", {});
    ASSERT_FALSE(r) << view;
    expect_clear_error(r.error(), "short_buffer.gltf");
    EXPECT_NE(r.error().message.find("images[0]: bufferViews[1] runs past the end of its buffer (8 bytes)"), std::string::npos)
        << r.error().message;
  }
}

TEST(GltfFuzz, RepeatedChannelsOnOneTargetKeepTheLast) {
  // 2,000 channels on one node's translation made frames x channels samples; the last one is the
  // one that counted, and now the only one sampled. Buffer: key time 1, (1, 2, 3), key time 1, (4, 5, 6).
  float data[8] = {1.0f, 1, 2, 3, 1.0f, 4, 5, 6};
  std::string channels;
  for (int i = 0; i < 2000; ++i) channels += R"({"sampler":0,"target":{"node":0,"path":"translation"}},)";
  channels += R"({"sampler":1,"target":{"node":0,"path":"translation"}})";
  const std::string t = R"({"asset":{"version":"2.0"},"nodes":[{"name":"a"}],
    "buffers":[{"byteLength":32,"uri":"data:application/octet-stream;base64,)" + base64(data, 32) + R"("}],
    "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":32}],
    "accessors":[{"bufferView":0,"componentType":5126,"count":1,"type":"SCALAR"},
                 {"bufferView":0,"byteOffset":4,"componentType":5126,"count":1,"type":"VEC3"},
                 {"bufferView":0,"byteOffset":16,"componentType":5126,"count":1,"type":"SCALAR"},
                 {"bufferView":0,"byteOffset":20,"componentType":5126,"count":1,"type":"VEC3"}],
    "animations":[{"samplers":[{"input":0,"output":1},{"input":2,"output":3}],"channels":[)" + channels + "]}]}";
  auto clips = assets::gltf_parse_animations(t, "many.gltf", {});
  ASSERT_TRUE(clips) << clips.error().message;
  ASSERT_EQ(clips->front().frames(), 31u);
  EXPECT_EQ(clips->front().local_positions(30, 0), glm::vec3(4, 5, 6));
  EXPECT_EQ(clips->front().local_positions(0, 0), glm::vec3(4, 5, 6));
}

TEST(GltfFuzz, ChannelsSharingAnAccessorHaveOneReadBudget) {
  // channels may all name one accessor: each read a copy, so a file's size did not bound the
  // memory (2^22 zero keys of VEC3 are 64 MiB a channel; 100 channels asked for 6.4 GB)
  std::string channels;
  for (int i = 0; i < 100; ++i) channels += std::string(i ? "," : "") + R"({"sampler":0,"target":{"node":)" + std::to_string(i) + R"(,"path":"translation"}})";
  std::string nodes;
  for (int i = 0; i < 100; ++i) nodes += std::string(i ? "," : "") + R"({"name":"n)" + std::to_string(i) + "\"}";
  const std::string t = R"({"asset":{"version":"2.0"},"nodes":[)" + nodes + R"(],
    "accessors":[{"componentType":5126,"count":4194304,"type":"SCALAR"},{"componentType":5126,"count":4194304,"type":"VEC3"}],
    "animations":[{"samplers":[{"input":0,"output":1}],"channels":[)" + channels + "]}]}";
  for (bool model : {false, true}) {
    auto message = model ? assets::gltf_parse_model(t, "shared.gltf", {}).error().message
                         : assets::gltf_parse_animations(t, "shared.gltf", {}).error().message;
    EXPECT_NE(message.find("shared.gltf: animations[0].channels[4]: the channels read more than 67108864 values"), std::string::npos)
        << message;
  }
}

TEST(LabelsFuzz, HeaderSizeIsLimited) {
  // every row keeps every column by name, so a wide header multiplied each row's memory
  std::string wide = "file,class";
  for (int i = 0; i < 1000; ++i) wide += ",c" + std::to_string(i);
  auto r = assets::labels_parse(wide + "\na,b" + std::string(1000, ',') + "\n", "dir/labels.csv");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("dir/labels.csv:1: 1002 columns (at most 1000)"), std::string::npos) << r.error().message;
  auto long_name = assets::labels_parse("file,class," + std::string(300, 'n') + "\na,b,c\n", "dir/labels.csv");
  ASSERT_FALSE(long_name);
  EXPECT_NE(long_name.error().message.find("dir/labels.csv:1: column name 'nnnn"), std::string::npos) << long_name.error().message;
  EXPECT_NE(long_name.error().message.find("...' is over 200 bytes"), std::string::npos) << long_name.error().message;
}

TEST(GltfFuzz, NodeTranslationPastFloatIsAnErrorNamingTheNode) {
  // 1e39 is a finite double but not a float: the skeleton's error quoted the node's whole name
  // (2,000 characters here), past the one-short-line rule
  const std::string t = R"({"asset":{"version":"2.0"},"nodes":[{"name":")" + std::string(2000, 'n') +
                        R"(","translation":[1e39,0,0]}],"animations":[]})";
  auto r = assets::gltf_parse_animations(t, "far.gltf", {});
  ASSERT_FALSE(r);
  expect_clear_error(r.error(), "far.gltf");
  EXPECT_NE(r.error().message.find("far.gltf: nodes[0]: translation or scale is not a finite float"), std::string::npos)
      << r.error().message;
}

TEST(DeepMimicFuzz, ParentAfterItsJointIsAShortError) {
  // parents must come first; the skeleton's message quoted the (long) joint name whole, past the
  // one-short-line rule
  std::string character = kDmCharacter;
  character.replace(character.find("\"chest\""), 7, "\"" + std::string(2000, 'c') + "\"");
  character.replace(character.find("\"Parent\": 0, \"AttachX\": 0, \"AttachY\": 0.2"), 11, "\"Parent\": 5");
  auto r = assets::deepmimic_parse("{\"Frames\": [" + dm_frame("0") + "]}", "m.txt", character, "c.txt");
  ASSERT_FALSE(r);
  expect_clear_error(r.error(), "c.txt");
  EXPECT_NE(r.error().message.find("c.txt: Skeleton.Joints[1].Parent 5 is not an earlier joint"), std::string::npos)
      << r.error().message;
}

// The input format table: every --format name finds its own row and reader, the motion rows'
// extensions are what motion_format_detect goes by, and the help text lists each of them.
TEST(InputFormats, NamesFindTheirRowAndDetectionFollowsTheExtensions) {
  const auto names = assets::input_format_names();
  const std::vector<std::string> expected = {"auto", "bvh", "gltf", "deepmimic", "utkinect", "msr3d", "msrc12"};
  EXPECT_EQ(names, expected);
  EXPECT_EQ(assets::input_format_find("auto"), nullptr);
  EXPECT_EQ(assets::input_format_find("fbx"), nullptr);
  EXPECT_EQ(assets::input_format_find("gltf")->motion, assets::MotionFormat::gltf);
  EXPECT_EQ(assets::input_format_find("deepmimic")->motion, assets::MotionFormat::deepmimic);
  EXPECT_EQ(assets::input_format_find("msr3d")->dataset, assets::KinectDataset::msr3d);
  EXPECT_FALSE(assets::input_format_find("msr3d")->motion);
  EXPECT_FALSE(assets::input_format_find("bvh")->dataset);
  EXPECT_EQ(assets::motion_formats_text(), "BVH .bvh, glTF .gltf/.glb/.vrm, DeepMimic .txt/.json");

  const auto dir = test::temp_dir();
  auto detect = [&](const std::string& name, const std::string& text) {
    EXPECT_TRUE(core::write_file_atomic(dir / name, text));
    return assets::motion_format_detect(dir / name);
  };
  EXPECT_EQ(detect("a.bvh", "HIERARCHY"), assets::MotionFormat::bvh);
  EXPECT_EQ(detect("a.BVH", "HIERARCHY"), assets::MotionFormat::bvh);
  EXPECT_EQ(detect("a.glb", "glTF"), assets::MotionFormat::gltf);
  EXPECT_EQ(detect("a.vrm", "glTF"), assets::MotionFormat::gltf);
  EXPECT_EQ(detect("a.json", "{\"Loop\": \"wrap\", \"Frames\": []}"), assets::MotionFormat::deepmimic);
  EXPECT_EQ(detect("a.txt", "{\"Frames\": []}"), assets::MotionFormat::deepmimic);
  EXPECT_EQ(detect("b.txt", "1 2 3"), std::nullopt);  // text that is not DeepMimic
  EXPECT_EQ(detect("a.fbx", "Kaydara"), std::nullopt);
  auto refused = assets::motion_load(dir / "a.fbx");
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("a.fbx: not a motion file this tool reads (BVH .bvh, glTF"), std::string::npos)
      << refused.error().message;
}

TEST(InputFormats, BodyStreamFilesAreTheCsvFilesButLabelsSorted) {
  const auto dir = test::temp_dir();
  for (const char* name : {"b.csv", "a.csv", "labels.csv", "notes.txt"}) ASSERT_TRUE(core::write_file_atomic(dir / name, "x"));
  std::filesystem::create_directory(dir / "folder.csv");
  auto files = assets::body_stream_files(dir);
  ASSERT_TRUE(files) << files.error().message;
  const std::vector<std::filesystem::path> expected = {dir / "a.csv", dir / "b.csv"};
  EXPECT_EQ(*files, expected);
  auto missing = assets::body_stream_files(dir / "nowhere");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("nowhere"), std::string::npos) << missing.error().message;
}
