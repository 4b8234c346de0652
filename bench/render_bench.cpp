// bench_render: frame time at 1280x720 on the Vulkan device (lavapipe here) for the default
// character and CesiumMan: render + readback of every frame, plus the CPU time spent computing
// the skinning palette (animation sampling, node globals, joint matrices) and recording commands.
//   bench_render [FRAMES]

#include <engine/core/fs.hpp>
#include <engine/render/renderer.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

using namespace engine;
using clk = std::chrono::steady_clock;

namespace {
double ms_since(clk::time_point t0) { return std::chrono::duration<double, std::milli>(clk::now() - t0).count(); }

void run(const std::filesystem::path& file, int frames) {
  auto model = assets::gltf_load_model(file);
  if (!model) {
    std::printf("| %s | error: %s |\n", file.filename().c_str(), model.error().message.c_str());
    return;
  }
  platform::HeadlessSurface surface(1280, 720);
  auto r = render::Renderer::create(surface, render::renderer_desc_from_environment());
  if (!r) {
    std::printf("| %s | error: %s |\n", file.filename().c_str(), r.error().message.c_str());
    return;
  }
  auto h = (*r)->upload_model(*model).value();
  int anim = model->animations.empty() ? -1 : 0;
  float dur = anim >= 0 ? model->animations[0].duration_s : 1.0f;
  auto p0 = render::model_pose_matrices(*model, assets::model_pose(*model, anim, 0.0f));
  glm::vec3 lo, hi;
  assets::model_bounds(*model, p0.node_globals, lo, hi);
  auto cam = render::Camera::frame_box(lo, hi, 1280.0f / 720.0f);
  std::vector<double> frame_ms, palette_ms, record_ms;
  for (int f = 0; f < frames + 10; ++f) {
    auto t0 = clk::now();
    auto tp = clk::now();
    auto pose = render::model_pose_matrices(*model, assets::model_pose(*model, anim, std::fmod(f / 30.0f, dur)));
    double pal = ms_since(tp);
    (void)(*r)->begin_frame(cam);
    (*r)->draw_grid();
    (*r)->draw_model(h, pose);
    (void)(*r)->end_frame();
    auto img = (*r)->read_pixels();
    if (f >= 10) {
      frame_ms.push_back(ms_since(t0));
      palette_ms.push_back(pal);
      record_ms.push_back((*r)->stats().record_ms);
    }
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::size_t verts = 0;
  for (const auto& m : model->meshes)
    for (const auto& p : m.primitives) verts += p.positions.size();
  double fm = median(frame_ms);
  std::printf("| %s | %zu | %.2f | %.0f | %.3f | %.3f |\n", file.filename().c_str(), verts, fm, 1000.0 / fm,
              median(palette_ms), median(record_ms));
}
}  // namespace

int main(int argc, char** argv) {
  int frames = argc > 1 ? std::atoi(argv[1]) : 120;
  std::printf("| model | vertices | frame ms (render + readback) | fps | palette CPU ms | record CPU ms |\n|---|---|---|---|---|---|\n");
  run(core::assets_dir() / "characters" / "humanoid.glb", frames);
  auto data = core::shared_data_dir();
  if (!data.empty()) {
    run(data / "gltf_khronos_samples" / "CesiumMan" / "glTF-Binary" / "CesiumMan.glb", frames);
    run(data / "gltf_humanoids" / "RobotExpressive" / "RobotExpressive.glb", frames);
  }
  return 0;
}
