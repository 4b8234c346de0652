// Every known humanoid through the main demo's path, headless: the default character and the
// glTF humanoids of ../shared/data play retrieved clips (idle and at least two transitions), and
// every written frame is checked against the pixels. The demo records where its CPU side puts
// the character (mesh bounds through the frame's camera, results.json "frames"); the rendered
// image must hold a silhouette there: far more pixels off the background inside that box than in
// the same-size floor strips beside it, the box inside the frame, and the character neither
// tiny nor filling the screen (its box 30-95% of the image height: the camera frames a
// character by its own rest height), standing on the floor (its lowest point within 8% of its
// height of y = 0, or above it by at most a jump). The pixel test: inside the box at least 10% of the pixels
// are off the background, and at least twice the share in the emptier strip plus 5% (a test
// panel: the share plus 5%).

#include <engine/core/fs.hpp>
#include <engine/core/process.hpp>
#include <engine/render/renderer.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>

using namespace engine;

namespace {

// Share of the pixels of [x0, x1) x [y0, y1) (clamped to the image) that differ from `bg` by more
// than 40 in some channel.
double off_background(const render::RgbaImage& img, int x0, int y0, int x1, int y1, const std::uint8_t* bg) {
  x0 = std::clamp(x0, 0, int(img.width)), x1 = std::clamp(x1, 0, int(img.width));
  y0 = std::clamp(y0, 0, int(img.height)), y1 = std::clamp(y1, 0, int(img.height));
  std::size_t off = 0, all = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const std::uint8_t* p = img.pixels.data() + (std::size_t(y) * img.width + std::size_t(x)) * 4;
      int d = 0;
      for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(p[c]) - int(bg[c])));
      off += d > 40;
      ++all;
    }
  return all ? double(off) / double(all) : 0.0;
}

// body_mesh: the model's mesh is the body (false: a test model whose mesh is a small panel on
// its skeleton, such as the VRM samples; it is checked for presence and framing, not height).
void check_character(const std::filesystem::path& character, const std::string& name, bool body_mesh = true) {
  const auto out = test::temp_dir() / name;
  const auto log = test::temp_dir() / (name + ".out"), err = test::temp_dir() / (name + ".err");
  auto rc = core::run_program(ENGINE_KINECT_RETRIEVAL,
                              {"kinect_retrieval", "--headless", "--character", character.string(), "--frames", "260", "--png-every", "20",
                               "--width", "1280", "--height", "720", "--out", out.string()},
                              log, err);
  ASSERT_TRUE(rc) << rc.error().message;
  ASSERT_EQ(*rc, 0) << core::read_file(err).value_or("");
  auto text = core::read_file(out / "results.json");
  ASSERT_TRUE(text) << text.error().message;
  const auto j = nlohmann::json::parse(*text);
  ASSERT_GE(j["frames"].size(), 10u);
  std::set<std::string> clips;
  for (const auto& f : j["frames"]) {
    const int frame = f["frame"].get<int>();
    SCOPED_TRACE(name + " frame " + std::to_string(frame));
    clips.insert(f["clip"].get<std::string>());
    auto img = render::read_png(out / fmt::format("frame_{:05d}.png", frame));
    ASSERT_TRUE(img) << img.error().message;
    ASSERT_EQ(img->width, f["width"].get<std::uint32_t>());
    const auto box = f["box"].get<std::array<float, 4>>();
    const float w = float(img->width), h = float(img->height);
    // inside the frame (a pixel or two of rounding), neither tiny nor filling it
    EXPECT_GE(box[0], -0.02f * w);
    EXPECT_GE(box[1], -0.02f * h);
    EXPECT_LE(box[2], 1.02f * w);
    EXPECT_LE(box[3], 1.02f * h);
    const float bh = box[3] - box[1], bw = box[2] - box[0];
    if (body_mesh) {
      EXPECT_GE(bh, 0.30f * h);
      EXPECT_LE(bh, 0.95f * h);
      // on the ground: the lowest point of the meshes at the floor (y = 0) within 8% of the
      // character's height (soles sink a little in a bow), or above it by at most a jump
      const float rest = f["rest_height_m"].get<float>(), lowest = f["lowest_m"].get<float>();
      ASSERT_GT(rest, 0.0f);
      EXPECT_GE(lowest, -0.08f * rest);
      EXPECT_LE(lowest, f["clip"].get<std::string>().empty() ? 0.08f * rest : 0.35f * rest);
    }
    // the silhouette is where the CPU puts the character: the background is the top right corner
    // (the panel is top left), the floor strips beside the box hold the grid and no character
    const std::uint8_t* bg = img->pixels.data() + (std::size_t(2) * img->width + img->width - 3) * 4;
    const int x0 = int(box[0]), y0 = int(box[1]), x1 = int(box[2]), y1 = int(box[3]);
    const double inside = off_background(*img, x0, y0, x1, y1, bg);
    const int strip = std::max(8, int(bw / 2));
    const double left = off_background(*img, x0 - strip - 4, y0, x0 - 4, y1, bg);
    const double right = off_background(*img, x1 + 4, y0, x1 + strip + 4, y1, bg);
    EXPECT_GE(inside, 0.10) << "box " << x0 << "," << y0 << " - " << x1 << "," << y1;
    // a body stands out from the floor grid; a test panel lying flat in a bow covers the grid itself
    const double factor = body_mesh ? 2.0 : 1.0;
    EXPECT_GE(inside, factor * std::min(left, right) + 0.05) << "inside " << inside << " left " << left << " right " << right;
  }
  // a second after each transition the character holds the clip's pose (within a degree)
  for (const auto& q : j["queries"])
    if (q["follow_error_deg"].get<double>() >= 0) {
      EXPECT_LT(q["follow_error_deg"].get<double>(), 1.0) << name;
    }
  // the contact sheet: the idle row, then one row per transition, five 192 x 144 tiles wide
  auto sheet = render::read_png(out / "contact_sheet.png");
  ASSERT_TRUE(sheet) << sheet.error().message;
  EXPECT_EQ(sheet->width, 5u * 192u);
  EXPECT_EQ(sheet->height, 144u * std::uint32_t(std::min<std::size_t>(j["queries"].size(), 12) + 1));
  // idle, then at least two retrievals, each playing its top clip
  EXPECT_TRUE(clips.count("")) << name;
  EXPECT_GE(clips.size(), 2u) << name;
  EXPECT_GE(j["queries"].size(), 2u) << name;
}

}  // namespace

TEST(CharacterFraming, DefaultCharacter) { check_character(test::source_dir() / "assets" / "characters" / "humanoid.glb", "humanoid"); }

TEST(CharacterFraming, RobotExpressive) {
  ENGINE_REQUIRE_DATA(dir, "gltf_humanoids/RobotExpressive");
  check_character(dir / "RobotExpressive.glb", "robot");
}

TEST(CharacterFraming, VrmHumanoids) {
  ENGINE_REQUIRE_DATA(dir, "gltf_humanoids/vrm_samples");
  std::size_t n = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.path().extension() == ".vrm") {
      check_character(e.path(), e.path().stem().string(), false);
      ++n;
    }
  EXPECT_GE(n, 2u);
}

TEST(CharacterFraming, CesiumManMappedByStructure) {
  ENGINE_REQUIRE_DATA(dir, "gltf_khronos_samples/CesiumMan/glTF-Binary");
  check_character(dir / "CesiumMan.glb", "cesium_man");
}

TEST(CharacterFraming, TheFoxIsRefusedWithOneMessage) {
  ENGINE_REQUIRE_DATA(dir, "gltf_khronos_samples/Fox/glTF-Binary");
  const auto log = test::temp_dir() / "fox.out", err = test::temp_dir() / "fox.err";
  auto rc = core::run_program(ENGINE_KINECT_RETRIEVAL, {"kinect_retrieval", "--headless", "--character", (dir / "Fox.glb").string(), "--frames", "10",
                                                        "--out", (test::temp_dir() / "fox").string()},
                              log, err);
  ASSERT_TRUE(rc) << rc.error().message;
  EXPECT_EQ(*rc, 1);
  const auto text = core::read_file(err).value_or("");
  EXPECT_NE(text.find("kinect_retrieval: error: "), std::string::npos) << text;
  EXPECT_NE(text.find("Fox.glb"), std::string::npos) << text;
  EXPECT_NE(text.find("not a humanoid"), std::string::npos) << text;
}
