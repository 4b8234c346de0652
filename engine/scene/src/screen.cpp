#include <engine/scene/scene.hpp>

#include <engine/core/fs.hpp>
#include <engine/core/log.hpp>
#include <engine/input/body_input.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <limits>

namespace engine::scene {
namespace {

Screen* open_screen(ecs::Registry& registry) {
  auto* s = registry.ctx().find<Screen>();
  return s && s->renderer && !s->error ? s : nullptr;
}

void fail(Screen& s, core::Error e) {
  if (!s.error) s.error = std::move(e);
  s.frame_open = false;
}

}  // namespace

core::Result<Screen*> screen_open(ecs::Registry& registry, const ScreenDesc& desc, std::string* fallback_reason) {
  Screen screen;
  if (!desc.headless) {
    auto w = platform::GlfwSurface::create(desc.width, desc.height, desc.title);
    if (w) {
      screen.window = w->get();
      screen.surface = std::move(*w);
    } else if (fallback_reason) {
      *fallback_reason = w.error().message;
    }
  }
  if (!screen.surface) screen.surface = std::make_unique<platform::HeadlessSurface>(desc.width, desc.height);
  screen.renderer_desc.validation = desc.validation;
  screen.renderer_desc.device_name = desc.device_name;
  ENGINE_TRY(renderer, render::Renderer::create(*screen.surface, screen.renderer_desc));
  screen.renderer = std::move(renderer);
  if (desc.ui) {
    ENGINE_TRY(ui, render::UiLayer::create(*screen.renderer, screen.window));
    screen.ui_layer = std::move(ui);
  }
  screen.ui = desc.ui;
  screen.title = desc.title;
  return &registry.ctx().emplace<Screen>(std::move(screen));
}

core::Result<Screen*> program_screen_open(ecs::Registry& registry, const ProgramScreenDesc& desc) {
  std::string fallback;
  auto screen = screen_open(registry, desc.screen, &fallback);
  if (!screen) return screen;
  if (!desc.screen.headless && (*screen)->headless())
    std::fprintf(stderr, "%s: %s; running headless into %s\n", desc.screen.title.c_str(), fallback.c_str(), desc.out.c_str());
  if ((*screen)->headless())
    if (auto out = frame_output_open(registry, desc.out, desc.png_every, desc.screen.title + ".mp4", desc.fps); !out)
      return core::unexpected(out.error());
  return screen;
}

core::Result<std::filesystem::path> program_screen_close(ecs::Registry& registry) {
  const auto* screen = registry.ctx().find<Screen>();
  auto video = frame_output_finish(registry);
  if (!video) {
    std::fprintf(stderr, "%s: warning: %s\n", screen ? screen->title.c_str() : "engine", video.error().message.c_str());
    video = std::filesystem::path();
  }
  if (screen && screen->renderer)
    if (auto n = screen->renderer->validation_messages(); n > 0)
      return core::fail(core::ErrorCode::device_error, "{} Vulkan validation messages", n);
  return video;
}

core::Result<FrameOutput*> frame_output_open(ecs::Registry& registry, const std::filesystem::path& folder, int png_every,
                                             const std::string& video_name, double fps) {
  ENGINE_TRY_STATUS(core::output_folder_make(folder, "--out"));
  FrameOutput out;
  out.folder = folder;
  out.png_every = std::max(1, png_every);
  const auto* screen = registry.ctx().find<Screen>();
  if (screen && screen->renderer && !video_name.empty()) {
    // an odd size or no ffmpeg on PATH leaves the video out, said once (the frames are written)
    const auto ext = screen->renderer->extent();
    auto v = render::VideoWriter::open(folder / video_name, ext.width, ext.height, fps);
    if (v) out.video.emplace(std::move(*v));
    else core::log_warn("no video: {}", v.error().message);
  }
  return &registry.ctx().emplace<FrameOutput>(std::move(out));
}

core::Result<std::filesystem::path> frame_output_finish(ecs::Registry& registry) {
  auto* out = registry.ctx().find<FrameOutput>();
  if (!out || !out->video) return std::filesystem::path();
  auto path = out->video->path();
  auto s = out->video->finish();
  out->video.reset();
  if (!s) return core::unexpected(s.error());
  return path;
}

render::Renderer* frame_renderer(ecs::Registry& registry) {
  auto* s = open_screen(registry);
  return s && s->frame_open ? s->renderer.get() : nullptr;
}

void update_cameras(ecs::Registry& registry, const core::FrameTime&) {
  auto* rigs = registry.ctx().find<SceneRigs>();
  const auto* screen = registry.ctx().find<Screen>();
  float aspect = 16.0f / 9.0f;
  if (screen && screen->renderer) {
    auto ext = screen->renderer->extent();
    aspect = float(ext.width) / float(std::max(1u, ext.height));
  }
  registry.view<FollowCamera>().each([&](FollowCamera& cam) {
    glm::vec3 lo_c(std::numeric_limits<float>::max()), hi_c(std::numeric_limits<float>::lowest());
    bool any = false;
    float tallest = 0.0f;  // the tallest target's rest height, as placed by its transform
    for (ecs::Entity e : cam.targets) {
      const Drawable* d = registry.alive(e) ? registry.try_get<Drawable>(e) : nullptr;
      if (!d || !rigs || d->rig >= rigs->rigs.size()) continue;
      const auto& rig = rigs->rigs[d->rig];
      glm::vec3 lo, hi;
      drawable_bounds(rig, drawable_matrices(rig, *d), lo, hi);
      const glm::vec3 c = 0.5f * (lo + hi);
      lo_c = glm::min(lo_c, c);
      hi_c = glm::max(hi_c, c);
      tallest = std::max(tallest, rig.rest_height * glm::length(glm::vec3(d->transform[1])));
      any = true;
    }
    if (!any) lo_c = hi_c = glm::vec3(0.0f);
    cam.centre = 0.5f * (lo_c + hi_c);
    // a character taller than the framed height: frame its own height, margins in proportion
    const float k = std::max(1.0f, tallest / (0.9f * cam.height_m));
    cam.framing_scale = k;
    const glm::vec2 margin = cam.margin * k;
    cam.camera = render::Camera::frame_box(glm::vec3(lo_c.x - margin.x, 0.0f, lo_c.z - margin.y),
                                           glm::vec3(hi_c.x + margin.x, cam.height_m * k, hi_c.z + margin.y), aspect,
                                           cam.yaw_deg, cam.pitch_deg);
  });
}

void begin_frame(ecs::Registry& registry, const core::FrameTime& t) {
  auto* s = open_screen(registry);
  if (!s) return;
  s->frame_open = false;
  s->presented = false;
  if (const auto* ctl = registry.ctx().find<RunControl>(); ctl && ctl->stop) return;  // the run ends: no frame
  render::Camera camera;
  bool have = false;
  registry.view<const FollowCamera>().each([&](const FollowCamera& c) {
    if (!have) camera = c.camera, have = true;
  });
  if (!have) {
    auto ext = s->renderer->extent();
    camera = render::Camera::frame_box(glm::vec3(-1.0f, 0.0f, -1.0f), glm::vec3(1.0f, 2.0f, 1.0f),
                                       float(ext.width) / float(std::max(1u, ext.height)));
  }
  auto began = s->renderer->begin_frame(camera);
  if (!began) return fail(*s, began.error());
  s->frame_open = *began;
  if (s->frame_open && s->ui_layer) s->ui_layer->new_frame(float(t.dt_s));
}

void draw_floors(ecs::Registry& registry, const core::FrameTime&) {
  render::Renderer* r = frame_renderer(registry);
  if (!r) return;
  registry.view<const Floor>().each([&](const Floor& f) {
    glm::vec3 centre = f.centre;
    if (const auto* cam = registry.alive(f.camera) ? registry.try_get<FollowCamera>(f.camera) : nullptr)
      centre = glm::vec3(std::round(cam->centre.x), 0.0f, std::round(cam->centre.z));
    r->draw_grid(f.half_size_m, f.step_m, centre);
  });
}

void draw_models(ecs::Registry& registry, const core::FrameTime&) {
  render::Renderer* r = frame_renderer(registry);
  auto* rigs = registry.ctx().find<SceneRigs>();
  if (!r || !rigs) return;
  auto& s = registry.ctx().get<Screen>();
  if (s.models.size() < rigs->rigs.size()) s.models.resize(rigs->rigs.size());
  registry.view<const Drawable>().each([&](const Drawable& d) {
    if (!d.visible || d.rig >= rigs->rigs.size() || s.error) return;
    const auto& rig = rigs->rigs[d.rig];
    auto& handle = s.models[d.rig];
    if (!handle) {
      auto h = r->upload_model(rig.model);
      if (!h) return fail(s, h.error());
      handle = *h;
    }
    r->draw_model(*handle, drawable_matrices(rig, d), d.options);
  });
}

void update_skeleton_overlays(ecs::Registry& registry, const core::FrameTime&) {
  registry.view<SkeletonOverlay>().each([&](SkeletonOverlay& o) {
    const auto* in = registry.alive(o.body) ? registry.try_get<input::BodyInput>(o.body) : nullptr;
    if (in && !in->recent.empty()) o.last = in->recent.back();
  });
}

void draw_skeletons(ecs::Registry& registry, const core::FrameTime&) {
  render::Renderer* r = frame_renderer(registry);
  if (!r) return;
  registry.view<const SkeletonOverlay>().each([&](const SkeletonOverlay& o) {
    if (!o.last) return;
    const auto& bf = *o.last;
    glm::vec3 centre(0.0f);
    float spread = 1.0f;  // beside a tall character, as far out as the framing grew
    if (const auto* cam = registry.alive(o.camera) ? registry.try_get<FollowCamera>(o.camera) : nullptr)
      centre = cam->centre, spread = cam->framing_scale;
    // feet on the floor, the torso over the anchor, turned to face the camera
    glm::vec3 torso = bf[anim::BodyJoint::torso];
    float feet = std::min(bf[anim::BodyJoint::left_foot].y, bf[anim::BodyJoint::right_foot].y);
    if (!std::isfinite(feet) || !std::isfinite(torso.x)) feet = 0.0f, torso = glm::vec3(0.0f);
    glm::mat4 xf = glm::translate(glm::mat4(1.0f), glm::vec3(centre.x + o.offset.x * spread, o.offset.y - feet, centre.z + o.offset.z * spread)) *
                   glm::rotate(glm::mat4(1.0f), glm::radians(o.yaw_deg), glm::vec3(0, 1, 0)) *
                   glm::translate(glm::mat4(1.0f), glm::vec3(-torso.x, 0.0f, -torso.z));
    r->draw_lines(render::body_skeleton_lines(bf, xf));
  });
}

void end_frame(ecs::Registry& registry, const core::FrameTime&) {
  auto* s = open_screen(registry);
  if (!s || !s->frame_open) return;
  if (auto st = s->renderer->end_frame(); !st) return fail(*s, st.error());
  s->frame_open = false;
  s->presented = true;
  s->presented_at = std::chrono::steady_clock::now();
}

void write_frames(ecs::Registry& registry, const core::FrameTime&) {
  auto* s = open_screen(registry);
  auto* out = registry.ctx().find<FrameOutput>();
  if (!s || !out || !s->presented || !s->headless()) return;
  auto img = s->renderer->read_pixels();
  if (!img) return fail(*s, img.error());
  if (out->video)
    if (auto st = out->video->add_frame(*img); !st) {
      core::log_warn("{}; the video is dropped", st.error().message);
      out->video.reset();
    }
  const auto* ctl = registry.ctx().find<RunControl>();
  const int frame = ctl ? ctl->frame : int(s->renderer->stats().frames);
  if (frame % out->png_every == 0) {
    if (auto st = render::write_png(out->folder / fmt::format("frame_{:05d}.png", frame), *img); !st) return fail(*s, st.error());
    ++out->pngs;
  }
}

}  // namespace engine::scene
