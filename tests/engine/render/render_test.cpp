// Render tests on lavapipe (ctest label `gpu`), always with the Khronos validation layer: any
// validation message fails the test. GPU skinning is checked against silhouettes rasterised on the
// CPU from CPU-skinned vertices with the same camera, so the GPU path does not check itself.

#include <engine/render/renderer.hpp>
#include <engine/render/ui_layer.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <imgui.h>

#include <cstdlib>
#include <utility>

using namespace engine;

#ifdef ENGINE_SANITIZER_BUILD
// lavapipe's driver module is unloaded before LeakSanitizer runs and reports as a leak from an
// "<unknown module>" (TOOLCHAIN.md section 1); suppressions cannot name it, so leak checking is
// off for this one executable. ASan and UBSan errors still fail the tests.
extern "C" const char* __asan_default_options() { return "detect_leaks=0"; }
#endif

namespace {

std::filesystem::path character() { return test::source_dir() / "assets" / "characters" / "humanoid.glb"; }

struct Headless {
  platform::HeadlessSurface surface;
  std::unique_ptr<render::Renderer> renderer;
  explicit Headless(std::uint32_t w, std::uint32_t h, glm::vec3 clear = glm::vec3(0.0f)) : surface(w, h) {
    render::RendererDesc d;
    d.validation = true;
    d.clear_color = clear;
    d = render::renderer_desc_from_environment(d);  // ENGINE_VK_DEVICE picks the device, as in the programs
    auto r = render::Renderer::create(surface, d);
    if (!r) ADD_FAILURE() << r.error().message;
    else renderer = std::move(*r);
  }
};

render::RgbaImage draw(render::Renderer& r, render::ModelHandle h, const assets::ModelData& m, int anim, float t,
                       const render::Camera& cam, bool silhouette) {
  auto pose = render::model_pose_matrices(m, assets::model_pose(m, anim, t));
  EXPECT_TRUE(r.begin_frame(cam).value());
  render::DrawOptions o;
  o.unlit = silhouette;
  o.override_color = silhouette;
  if (!silhouette) r.draw_grid();
  r.draw_model(h, pose, o);
  EXPECT_TRUE(r.end_frame());
  return r.read_pixels().value();
}

// Silhouette of the CPU-skinned triangles, rasterised at pixel centres.
std::vector<std::uint8_t> cpu_silhouette(const assets::ModelData& m, int anim, float t, const glm::mat4& view_proj,
                                         std::uint32_t w, std::uint32_t h) {
  std::vector<std::uint8_t> mask(std::size_t(w) * h, 0);
  auto pose = render::model_pose_matrices(m, assets::model_pose(m, anim, t));
  for (std::size_t n = 0; n < m.nodes.size(); ++n) {
    const auto& node = m.nodes[n];
    if (node.mesh < 0) continue;
    std::span<const glm::mat4> palette;
    if (node.skin >= 0) palette = std::span<const glm::mat4>(pose.palette).subspan(pose.skin_offsets[std::size_t(node.skin)]);
    for (const auto& prim : m.meshes[std::size_t(node.mesh)].primitives) {
      auto world = assets::model_skin_positions(prim, prim.joints.empty() ? std::span<const glm::mat4>{} : palette,
                                                pose.node_globals[n]);
      std::vector<glm::vec2> px(world.size());
      for (std::size_t v = 0; v < world.size(); ++v) {
        glm::vec4 c = view_proj * glm::vec4(world[v], 1.0f);
        px[v] = {(c.x / c.w * 0.5f + 0.5f) * float(w), (c.y / c.w * 0.5f + 0.5f) * float(h)};
      }
      for (std::size_t k = 0; k + 2 < prim.indices.size(); k += 3) {
        glm::vec2 a = px[prim.indices[k]], b = px[prim.indices[k + 1]], c = px[prim.indices[k + 2]];
        float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        if (std::abs(area) < 1e-12f) continue;
        int x0 = std::max(0, int(std::floor(std::min({a.x, b.x, c.x})))), x1 = std::min(int(w) - 1, int(std::ceil(std::max({a.x, b.x, c.x}))));
        int y0 = std::max(0, int(std::floor(std::min({a.y, b.y, c.y})))), y1 = std::min(int(h) - 1, int(std::ceil(std::max({a.y, b.y, c.y}))));
        for (int y = y0; y <= y1; ++y)
          for (int x = x0; x <= x1; ++x) {
            glm::vec2 p(float(x) + 0.5f, float(y) + 0.5f);
            float e0 = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
            float e1 = (c.x - b.x) * (p.y - b.y) - (c.y - b.y) * (p.x - b.x);
            float e2 = (a.x - c.x) * (p.y - c.y) - (a.y - c.y) * (p.x - c.x);
            bool inside = area > 0 ? (e0 >= 0 && e1 >= 0 && e2 >= 0) : (e0 <= 0 && e1 <= 0 && e2 <= 0);
            if (inside) mask[std::size_t(y) * w + std::size_t(x)] = 1;
          }
      }
    }
  }
  return mask;
}

double iou(const render::RgbaImage& img, const std::vector<std::uint8_t>& cpu) {
  std::size_t inter = 0, uni = 0;
  for (std::size_t i = 0; i < cpu.size(); ++i) {
    bool g = img.pixels[i * 4] > 127 || img.pixels[i * 4 + 1] > 127 || img.pixels[i * 4 + 2] > 127;
    bool c = cpu[i] != 0;
    inter += g && c;
    uni += g || c;
  }
  return uni ? double(inter) / double(uni) : 1.0;
}

void check_gpu_matches_cpu(const std::filesystem::path& file) {
  SCOPED_TRACE(file.string());
  auto model = assets::gltf_load_model(file);
  ASSERT_TRUE(model) << model.error().message;
  const std::uint32_t W = 320, H = 240;
  Headless hl(W, H);
  ASSERT_TRUE(hl.renderer);
  auto handle = hl.renderer->upload_model(*model);
  ASSERT_TRUE(handle);
  int anim = model->animations.empty() ? -1 : 0;
  float dur = anim >= 0 ? model->animations[0].duration_s : 0.0f;
  for (float frac : {0.0f, 0.37f, 0.81f}) {
    float t = frac * dur;
    auto pose = render::model_pose_matrices(*model, assets::model_pose(*model, anim, t));
    glm::vec3 lo, hi;
    assets::model_bounds(*model, pose.node_globals, lo, hi);
    auto cam = render::Camera::frame_box(lo, hi, float(W) / float(H));
    auto img = draw(*hl.renderer, *handle, *model, anim, t, cam, true);
    auto cpu = cpu_silhouette(*model, anim, t, cam.view_proj(), W, H);
    std::size_t covered = 0;
    for (auto c : cpu) covered += c;
    ASSERT_GT(covered, 200u) << "model does not fill the view";
    EXPECT_GE(iou(img, cpu), 0.98) << "t = " << t;
  }
  EXPECT_EQ(hl.renderer->validation_messages(), 0u);
}

}  // namespace

TEST(RenderSkinning, GpuMatchesCpuDefaultCharacter) { check_gpu_matches_cpu(character()); }

TEST(RenderSkinning, GpuMatchesCpuCesiumMan) {
  ENGINE_REQUIRE_DATA(dir, "gltf_khronos_samples/CesiumMan/glTF-Binary");
  check_gpu_matches_cpu(dir / "CesiumMan.glb");
}

TEST(RenderSkinning, GpuMatchesCpuAssetGeneratorSkins) {
  ENGINE_REQUIRE_DATA(dir, "gltf_asset_generator_skins");
  int models = 0;
  for (const char* sub : {"Animation_Skin", "Animation_SkinType"}) {
    if (!std::filesystem::exists(dir / sub)) {
      test::report_partial_skip((dir / sub).string() + " is absent");
      continue;
    }
    std::vector<std::filesystem::path> files;
    for (auto& e : std::filesystem::directory_iterator(dir / sub))
      if (e.path().extension() == ".gltf") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      check_gpu_matches_cpu(f);
      ++models;
    }
  }
  EXPECT_GE(models, 10);
}

TEST(RenderFrames, DifferOverTimeAndRepeatIdentically) {
  auto model = assets::gltf_load_model(character()).value();
  Headless hl(256, 192, glm::vec3(0.1f, 0.1f, 0.15f));
  ASSERT_TRUE(hl.renderer);
  auto h = hl.renderer->upload_model(model).value();
  int walk = assets::model_find_animation(model, "walk");
  ASSERT_GE(walk, 0);
  auto pose0 = render::model_pose_matrices(model, assets::model_pose(model, walk, 0.0f));
  glm::vec3 lo, hi;
  assets::model_bounds(model, pose0.node_globals, lo, hi);
  hi += glm::vec3(0.5f, 0.0f, 2.0f);  // room for the walk
  auto cam = render::Camera::frame_box(lo, hi, 256.0f / 192.0f);
  auto a = draw(*hl.renderer, h, model, walk, 0.2f, cam, false);
  auto b = draw(*hl.renderer, h, model, walk, 0.9f, cam, false);
  auto c = draw(*hl.renderer, h, model, walk, 0.2f, cam, false);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.pixels.size(); i += 4) differ += a.pixels[i] != b.pixels[i] || a.pixels[i + 1] != b.pixels[i + 1];
  EXPECT_GT(differ, a.pixels.size() / 4 / 100) << "frames 0.7 s apart should differ in over 1% of pixels";
  EXPECT_EQ(a.pixels, c.pixels) << "the same time must render identically";
  EXPECT_EQ(hl.renderer->validation_messages(), 0u);
}

TEST(RenderFrames, ReadbackOrientationAndDepth) {
  // a white unlit character in front of the grid: the head (top of the box) lands in the top rows
  auto model = assets::gltf_load_model(character()).value();
  Headless hl(200, 200);
  ASSERT_TRUE(hl.renderer);
  auto h = hl.renderer->upload_model(model).value();
  auto pose = render::model_pose_matrices(model, assets::model_pose(model, -1, 0.0f));
  glm::vec3 lo, hi;
  assets::model_bounds(model, pose.node_globals, lo, hi);
  auto cam = render::Camera::frame_box(lo, hi, 1.0f, 0.0f, 0.0f);
  auto img = draw(*hl.renderer, h, model, -1, 0.0f, cam, true);
  auto row_has = [&](std::uint32_t y) {
    for (std::uint32_t x = 0; x < img.width; ++x)
      if (img.pixels[(std::size_t(y) * img.width + x) * 4] > 127) return true;
    return false;
  };
  std::uint32_t top = 0, bottom = img.height - 1;
  while (top < img.height && !row_has(top)) ++top;
  while (bottom > 0 && !row_has(bottom)) --bottom;
  ASSERT_LT(top, bottom);
  // the head is narrower than the shoulders: the first lit row is narrow, a row a quarter down is wide
  auto width_at = [&](std::uint32_t y) {
    int n = 0;
    for (std::uint32_t x = 0; x < img.width; ++x) n += img.pixels[(std::size_t(y) * img.width + x) * 4] > 127;
    return n;
  };
  EXPECT_LT(width_at(top + 2), width_at(top + (bottom - top) / 4));
}

TEST(RenderPlatform, NoDisplayIsAClearError) {
  const char* old = std::getenv("DISPLAY");
  std::string saved = old ? old : "";
  ::unsetenv("DISPLAY");
  const char* way = std::getenv("WAYLAND_DISPLAY");
  std::string saved_way = way ? way : "";
  ::unsetenv("WAYLAND_DISPLAY");
  auto w = platform::GlfwSurface::create(320, 240, "test");
  if (!saved.empty()) ::setenv("DISPLAY", saved.c_str(), 1);
  if (!saved_way.empty()) ::setenv("WAYLAND_DISPLAY", saved_way.c_str(), 1);
  ASSERT_FALSE(w);
  EXPECT_NE(w.error().message.find("display"), std::string::npos);
}

TEST(RenderDevice, UnknownDeviceNameIsAnError) {
  platform::HeadlessSurface s(64, 64);
  render::RendererDesc d;
  d.device_name = "no-such-gpu-4000";
  auto r = render::Renderer::create(s, d);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("no-such-gpu-4000"), std::string::npos);
  EXPECT_NE(r.error().message.find("llvmpipe"), std::string::npos);  // lists what it found
}

TEST(RenderModels, RealCharactersRenderWithoutValidationMessages) {
  ENGINE_REQUIRE_DATA(dir, "gltf_khronos_samples/Fox/glTF-Binary");
  std::vector<std::filesystem::path> files = {dir / "Fox.glb", test::data_dir() / "gltf_khronos_samples/Fox/glTF/Fox.gltf",
                                              test::data_dir() / "gltf_humanoids/RobotExpressive/RobotExpressive.glb"};
  Headless hl(320, 240, glm::vec3(0.0f));
  ASSERT_TRUE(hl.renderer);
  for (const auto& f : files) {
    if (!std::filesystem::exists(f)) {
      test::report_partial_skip(f.string() + " is absent");
      continue;
    }
    SCOPED_TRACE(f.string());
    auto model = assets::gltf_load_model(f);
    ASSERT_TRUE(model) << model.error().message;
    auto h = hl.renderer->upload_model(*model);
    ASSERT_TRUE(h);
    auto pose = render::model_pose_matrices(*model, assets::model_pose(*model, 0, 0.5f));
    glm::vec3 lo, hi;
    assets::model_bounds(*model, pose.node_globals, lo, hi);
    auto img = draw(*hl.renderer, *h, *model, 0, 0.5f, render::Camera::frame_box(lo, hi, 320.0f / 240.0f), false);
    std::size_t lit = 0;
    for (std::size_t i = 0; i < img.pixels.size(); i += 4) lit += img.pixels[i] > 40 || img.pixels[i + 1] > 40;
    EXPECT_GT(lit, 2000u);  // the model (textured or not) covers a good part of the view
  }
  EXPECT_EQ(hl.renderer->validation_messages(), 0u);
}

namespace {
// A white silhouette of the default character framed for the image's aspect, as one frame.
render::RgbaImage draw_framed(render::Renderer& r, render::ModelHandle h, const assets::ModelData& m, platform::Extent size) {
  auto pose = render::model_pose_matrices(m, assets::model_pose(m, -1, 0.0f));
  glm::vec3 lo, hi;
  assets::model_bounds(m, pose.node_globals, lo, hi);
  auto cam = render::Camera::frame_box(lo, hi, float(size.width) / float(size.height));
  return draw(r, h, m, -1, 0.0f, cam, true);
}
}  // namespace

// Issue 12 item 3: a resize works on both targets. Headless: the offscreen target follows
// HeadlessSurface::resize between frames, read_pixels returns the new size, and the pixels are
// those of a renderer made at that size (so nothing of the old size is left in the frame).
TEST(RenderTarget, HeadlessResizeBetweenFramesRendersAtTheNewSize) {
  auto model = assets::gltf_load_model(character()).value();
  Headless hl(160, 120);
  ASSERT_TRUE(hl.renderer);
  auto h = hl.renderer->upload_model(model).value();
  auto first = draw_framed(*hl.renderer, h, model, hl.surface.extent());
  EXPECT_EQ(first.width, 160u);
  EXPECT_EQ(first.height, 120u);
  for (auto [w, hgt] : {std::pair{96u, 200u}, std::pair{320u, 240u}, std::pair{64u, 64u}}) {
    SCOPED_TRACE(fmt::format("{}x{}", w, hgt));
    hl.surface.resize(w, hgt);
    auto img = draw_framed(*hl.renderer, h, model, hl.surface.extent());
    ASSERT_EQ(img.width, w);
    ASSERT_EQ(img.height, hgt);
    ASSERT_EQ(img.pixels.size(), std::size_t(w) * hgt * 4);
    EXPECT_EQ(hl.renderer->extent().width, w);
    EXPECT_EQ(hl.renderer->extent().height, hgt);
    Headless fresh(w, hgt);
    ASSERT_TRUE(fresh.renderer);
    auto fh = fresh.renderer->upload_model(model).value();
    auto expected = draw_framed(*fresh.renderer, fh, model, fresh.surface.extent());
    EXPECT_EQ(img.pixels, expected.pixels) << "a resized target renders what a new one of that size does";
    std::size_t lit = 0;
    for (std::size_t i = 0; i < img.pixels.size(); i += 4) lit += img.pixels[i] > 127;
    EXPECT_GT(lit, std::size_t(w) * hgt / 50);
  }
  EXPECT_EQ(hl.renderer->validation_messages(), 0u);
}

namespace {
// One headless frame over a black clear, with an ImGui window of text when `ui` is given: the
// pixels that are not black.
std::size_t ui_frame_lit_pixels(render::Renderer& r, render::UiLayer* ui) {
  EXPECT_TRUE(r.begin_frame(render::Camera::frame_box(glm::vec3(-1.0f), glm::vec3(1.0f), 1.0f)).value());
  if (ui) {
    ui->new_frame(1.0f / 30.0f);
    ImGui::SetNextWindowPos(ImVec2(4.0f, 4.0f));
    ImGui::SetNextWindowSize(ImVec2(120.0f, 60.0f));
    ImGui::Begin("panel");
    ImGui::TextUnformatted("a panel");
    ImGui::End();
  }
  EXPECT_TRUE(r.end_frame());
  auto img = r.read_pixels().value();
  std::size_t lit = 0;
  for (std::size_t i = 0; i < img.pixels.size(); i += 4) lit += img.pixels[i] > 8 || img.pixels[i + 1] > 8 || img.pixels[i + 2] > 8;
  return lit;
}
}  // namespace

// A UiLayer and its Renderer may go in either order. The renderer going first detaches the layer:
// the layer's device objects are freed while the device lives (the validation layer reports any
// left at vkDestroyDevice, on stderr), and the layer draws nothing after and is destroyed cleanly.
TEST(RenderUi, LayerAndRendererMayBeDestroyedInEitherOrder) {
  for (const bool renderer_first : {false, true}) {
    SCOPED_TRACE(renderer_first ? "renderer first" : "layer first");
    auto hl = std::make_unique<Headless>(160, 120);
    ASSERT_TRUE(hl->renderer);
    auto ui = render::UiLayer::create(*hl->renderer, nullptr);
    ASSERT_TRUE(ui) << ui.error().message;
    EXPECT_TRUE((*ui)->attached());
    EXPECT_EQ(ui_frame_lit_pixels(*hl->renderer, nullptr), 0u);
    EXPECT_GT(ui_frame_lit_pixels(*hl->renderer, ui->get()), 120u * 60u / 2) << "the panel is drawn";
    EXPECT_EQ(hl->renderer->validation_messages(), 0u);
    testing::internal::CaptureStderr();
    if (renderer_first) {
      hl.reset();
      EXPECT_FALSE((*ui)->attached());
      (*ui)->new_frame(1.0f / 30.0f);  // nothing to draw into: a no-op, not a use of the dead renderer
      EXPECT_NE((*ui)->context(), nullptr);
      ui->reset();
    } else {
      ui->reset();
      EXPECT_EQ(ui_frame_lit_pixels(*hl->renderer, nullptr), 0u) << "the layer took itself off the renderer";
      hl.reset();
    }
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(err.find("vulkan validation"), std::string::npos) << err;
  }
}

// Windowed: the swapchain target follows the window's size. Needs a display (ctest runs it under
// a private Xvfb as RenderWindow.ResizeUnderXvfb); skipped without one.
TEST(RenderWindow, SwapchainFollowsAResizedWindow) {
  auto w = platform::GlfwSurface::create(320, 240, "resize test");
  if (!w) GTEST_SKIP() << w.error().message;
  render::RendererDesc d;
  d.validation = true;
  d = render::renderer_desc_from_environment(d);
  auto r = render::Renderer::create(**w, d);
  ASSERT_TRUE(r) << r.error().message;
  auto model = assets::gltf_load_model(character()).value();
  auto h = (*r)->upload_model(model).value();
  auto pose = render::model_pose_matrices(model, assets::model_pose(model, -1, 0.0f));
  glm::vec3 lo, hi;
  assets::model_bounds(model, pose.node_globals, lo, hi);
  auto frame = [&] {
    (*w)->poll_events();
    auto began = (*r)->begin_frame(render::Camera::frame_box(lo, hi, 4.0f / 3.0f));
    EXPECT_TRUE(began);
    if (!began || !*began) return false;
    (*r)->draw_grid();
    (*r)->draw_model(h, pose);
    EXPECT_TRUE((*r)->end_frame());
    return true;
  };
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(frame());
  EXPECT_EQ((*r)->extent().width, 320u);
  EXPECT_EQ((*r)->extent().height, 240u);
  (*w)->resize(400, 300);
  // the window system applies the size when it gets to it: a bounded number of frames, no clock
  int frames = 0;
  while (frames < 30 && ((*r)->extent().width != 400u || (*r)->extent().height != 300u)) frame(), ++frames;
  EXPECT_EQ((*r)->extent().width, 400u);
  EXPECT_EQ((*r)->extent().height, 300u);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(frame());
  EXPECT_EQ((*r)->extent().width, 400u);
  EXPECT_FALSE((*r)->read_pixels()) << "a window does not read back";
  EXPECT_EQ((*r)->validation_messages(), 0u);
}
