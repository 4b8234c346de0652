// viewer: plays a glTF file's animation through the engine's Vulkan renderer.
//   viewer FILE.glb [--animation NAME] [--headless --frames N --out DIR] [--width W --height H]
// Headless writes numbered PNGs (and viewer.mp4 when ffmpeg is on PATH); windowed runs until closed.
// With no display the window cannot open: the viewer says so once and renders headless instead.

#include <engine/assets/body_stream_io.hpp>
#include <engine/assets/kinect_datasets.hpp>
#include <engine/assets/gltf_model.hpp>
#include <engine/core/cli_checks.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/log.hpp>
#include <engine/core/main_guard.hpp>
#include <engine/core/time.hpp>
#include <engine/render/renderer.hpp>
#include <engine/render/video.hpp>

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>

using namespace engine;

namespace {

int run(int argc, char** argv) {
  CLI::App app{"viewer: play a glTF file's animation (Vulkan; headless or in a window)"};
  std::string file, animation, out_dir = "viewer_out";
  bool headless = false, validation = false;
  int frames = 60;
  std::uint32_t width = 1280, height = 720;
  double fps = 30.0;
  app.add_option("FILE", file, "glTF or GLB file")->required();
  app.add_option("--animation", animation, "animation name (default: the first)");
  app.add_flag("--headless", headless, "render offscreen and write PNGs");
  app.add_option("--frames", frames, "frames to render headless")->check(core::whole_in(1, 1000000));
  app.add_option("--out", out_dir, "output folder for PNGs/mp4");
  app.add_option("--width", width, "image width")->check(core::whole_in(16, 8192));
  app.add_option("--height", height, "image height")->check(core::whole_in(16, 8192));
  app.add_option("--fps", fps, "animation frames per second")->check(core::finite_in(1, 1000));
  app.add_flag("--validation", validation, "enable the Khronos validation layer");
  std::string stream_file;
  app.add_option("--stream", stream_file, "body stream CSV or Kinect dataset skeleton file to draw as a skeleton beside the character");
  if (auto rc = engine::core::cli_parse(app, "viewer", argc, argv)) return *rc;
  {
    // the frames and the video written into --out may not replace an input kept there
    const std::vector<std::filesystem::path> inputs{file, stream_file};
    const std::vector<std::string_view> written{"frame_*.png", "viewer.mp4"};
    if (auto st = core::refuse_inputs_among_outputs(out_dir, inputs, written); !st) {
      std::fprintf(stderr, "viewer: error: %s\n", st.error().message.c_str());
      return 1;
    }
  }

  auto model = assets::gltf_load_model(file);
  if (!model) {
    std::fprintf(stderr, "viewer: error: %s\n", model.error().message.c_str());
    return 1;
  }
  int anim = model->animations.empty() ? -1 : 0;
  if (!animation.empty()) {
    anim = assets::model_find_animation(*model, animation);
    if (anim < 0) {
      std::string names;
      for (const auto& a : model->animations) names += " " + a.name;
      std::fprintf(stderr, "viewer: error: %s has no animation '%s' (it has:%s)\n", file.c_str(), animation.c_str(), names.c_str());
      return 1;
    }
  }

  std::optional<anim::BodyStream> stream;
  if (!stream_file.empty()) {
    auto st = assets::skeleton_recording_load(stream_file);
    if (!st) {
      std::fprintf(stderr, "viewer: error: %s\n", st.error().message.c_str());
      return 1;
    }
    stream = std::move(*st);
  }
  std::unique_ptr<platform::Surface> surface;
  if (!headless) {
    auto window = platform::GlfwSurface::create(width, height, "viewer: " + file);
    if (window) surface = std::move(*window);
    else {
      std::fprintf(stderr, "viewer: %s; rendering headless into %s\n", window.error().message.c_str(), out_dir.c_str());
      headless = true;
    }
  }
  if (headless) surface = std::make_unique<platform::HeadlessSurface>(width, height);
  render::RendererDesc desc;
  desc.validation = validation;
  desc = render::renderer_desc_from_environment(desc);  // ENGINE_VK_VALIDATION=1, ENGINE_VK_DEVICE
  auto renderer = render::Renderer::create(*surface, desc);
  if (!renderer) {
    std::fprintf(stderr, "viewer: error: %s\n", renderer.error().message.c_str());
    return 1;
  }
  auto& r = **renderer;
  auto handle = r.upload_model(*model);
  if (!handle) {
    std::fprintf(stderr, "viewer: error: %s\n", handle.error().message.c_str());
    return 1;
  }
  // frame the camera on the animation's first pose
  auto first = render::model_pose_matrices(*model, assets::model_pose(*model, anim, 0.0f));
  glm::vec3 lo, hi;
  assets::model_bounds(*model, first.node_globals, lo, hi);
  const float duration = anim >= 0 ? model->animations[std::size_t(anim)].duration_s : 0.0f;
  std::optional<render::VideoWriter> video;
  if (headless) {
    if (auto st = core::output_folder_make(out_dir, "--out"); !st) {
      std::fprintf(stderr, "viewer: error: %s\n", st.error().message.c_str());
      return 1;
    }
    {  // an odd size or no ffmpeg on PATH leaves the video out, said once (the frames are written)
      auto v = render::VideoWriter::open(std::filesystem::path(out_dir) / "viewer.mp4", width, height, fps);
      if (v) video.emplace(std::move(*v));
      else std::fprintf(stderr, "viewer: warning: no video: %s\n", v.error().message.c_str());
    }
  }
  std::printf("viewer: %s on %s, %zu nodes, animation %s (%.2f s)\n", file.c_str(), r.device_name().c_str(), model->nodes.size(),
              anim >= 0 ? model->animations[std::size_t(anim)].name.c_str() : "none", duration);
  auto clock = core::FrameClock::fixed_step(1.0 / fps);
  auto real = core::FrameClock::real_time();
  const bool frame_limit = headless || app.count("--frames") > 0;  // windowed: until closed, or N frames
  for (int f = 0; frame_limit ? f < frames : !surface->should_close(); ++f) {
    if (!headless && surface->should_close()) break;
    surface->poll_events();
    double t = headless ? clock.tick().time_s : real.tick().time_s;
    float ta = duration > 0 ? float(std::fmod(t, double(duration))) : 0.0f;
    auto pose = render::model_pose_matrices(*model, assets::model_pose(*model, anim, ta));
    auto ext = r.extent();
    auto cam = render::Camera::frame_box(lo, hi, float(std::max(1u, ext.width)) / float(std::max(1u, ext.height)));
    auto began = r.begin_frame(cam);
    if (!began) {
      std::fprintf(stderr, "viewer: error: %s\n", began.error().message.c_str());
      return 1;
    }
    if (!*began) continue;  // minimised
    float ground = lo.y, size = std::max(hi.x - lo.x, hi.z - lo.z);
    r.draw_grid(size, size / 8.0f, glm::vec3(0.5f * (lo.x + hi.x), ground, 0.5f * (lo.z + hi.z)));
    r.draw_model(*handle, pose);
    if (stream && !stream->frames.empty()) {
      // the stream's frame at this time, its torso placed one body-width to the character's right
      const auto& frames_s = stream->frames;
      double ts = frames_s.front().time_s + std::fmod(t, std::max(1e-3, stream->duration_s()));
      auto it = std::lower_bound(frames_s.begin(), frames_s.end(), ts, [](const anim::BodyFrame& a, double v) { return a.time_s < v; });
      const auto& bf = it == frames_s.end() ? frames_s.back() : *it;
      glm::vec3 torso = bf[anim::BodyJoint::torso];
      float feet = std::min(bf[anim::BodyJoint::left_foot].y, bf[anim::BodyJoint::right_foot].y);
      if (!std::isfinite(feet)) feet = torso.y - 1.0f;
      glm::vec3 place(hi.x + 0.5f * (hi.x - lo.x), ground, 0.5f * (lo.z + hi.z));
      glm::mat4 xf = glm::translate(glm::mat4(1.0f), place - glm::vec3(torso.x, feet, torso.z));
      r.draw_lines(render::body_skeleton_lines(bf, xf));
    }
    if (auto s = r.end_frame(); !s) {
      std::fprintf(stderr, "viewer: error: %s\n", s.error().message.c_str());
      return 1;
    }
    if (headless) {
      auto img = r.read_pixels();
      if (!img) {
        std::fprintf(stderr, "viewer: error: %s\n", img.error().message.c_str());
        return 1;
      }
      auto path = std::filesystem::path(out_dir) / fmt::format("frame_{:04d}.png", f);
      if (auto s = render::write_png(path, *img); !s) {
        std::fprintf(stderr, "viewer: error: %s\n", s.error().message.c_str());
        return 1;
      }
      if (video)
        if (auto s = video->add_frame(*img); !s) {
          std::fprintf(stderr, "viewer: warning: %s; the video is dropped\n", s.error().message.c_str());
          video.reset();
        }
    }
  }
  if (headless) {
    std::printf("viewer: wrote %d frames to %s\n", frames, out_dir.c_str());
    if (video) {
      if (auto s = video->finish(); s) std::printf("viewer: wrote %s\n", video->path().c_str());
      else std::fprintf(stderr, "viewer: warning: %s\n", s.error().message.c_str());
    }
  }
  if (r.validation_messages() > 0) {
    std::fprintf(stderr, "viewer: error: %u validation messages\n", r.validation_messages());
    return 1;
  }
  std::printf("viewer: done, %llu frames, last frame recorded in %.3f ms\n", static_cast<unsigned long long>(r.stats().frames),
              r.stats().record_ms);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return engine::core::guarded_main("viewer", [&] { return run(argc, argv); });
}
