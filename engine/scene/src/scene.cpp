#include <engine/scene/scene.hpp>

#include <chrono>

namespace engine::scene {

core::Status install(ecs::Registry& registry, ecs::Schedule& schedule) {
  if (schedule.has_system("scene.animation")) return {};
  if (!registry.ctx().find<SceneRigs>()) registry.ctx().emplace<SceneRigs>();
  if (!registry.ctx().find<RunControl>()) registry.ctx().emplace<RunControl>();
  ENGINE_TRY_STATUS(schedule.ensure_phase("frame", "animation"));
  ENGINE_TRY_STATUS(schedule.ensure_phase("render", "frame"));
  ENGINE_TRY_STATUS(schedule.ensure_phase("present", "render"));
  ENGINE_TRY_STATUS(schedule.add_system("animation", "scene.puppets", update_puppets));
  ENGINE_TRY_STATUS(schedule.add_system("animation", "scene.animation", update_animation));
  ENGINE_TRY_STATUS(schedule.add_system("animation", "scene.skeletons", update_skeleton_overlays));
  ENGINE_TRY_STATUS(schedule.add_system("animation", "scene.traces", update_motion_traces));
  ENGINE_TRY_STATUS(schedule.add_system("frame", "scene.camera", update_cameras));
  ENGINE_TRY_STATUS(schedule.add_system("frame", "scene.begin_frame", begin_frame));
  ENGINE_TRY_STATUS(schedule.add_system("render", "scene.draw_floors", draw_floors));
  ENGINE_TRY_STATUS(schedule.add_system("render", "scene.draw_models", draw_models));
  ENGINE_TRY_STATUS(schedule.add_system("render", "scene.draw_skeletons", draw_skeletons));
  ENGINE_TRY_STATUS(schedule.add_system("present", "scene.end_frame", end_frame));
  ENGINE_TRY_STATUS(schedule.add_system("present", "scene.write_frames", write_frames));
  return {};
}

core::Result<RunStats> run(ecs::Registry& registry, ecs::Schedule& schedule, const RunOptions& options) {
  if (!registry.ctx().find<RunControl>()) registry.ctx().emplace<RunControl>();
  auto clock = core::FrameClock::fixed_step(options.dt_s);
  RunStats stats;
  int frame = 0;
  for (;; ++frame) {
    if (options.max_frames > 0 && frame >= options.max_frames) break;
    auto* screen = registry.ctx().find<Screen>();
    if (screen && screen->surface) {
      screen->surface->poll_events();
      if (screen->window && (screen->window->should_close() || screen->window->key_down(options.quit_key))) break;
    }
    auto ft = clock.tick();
    auto& control = registry.ctx().get<RunControl>();
    control.frame = frame;
    const auto t0 = std::chrono::steady_clock::now();
    schedule.run(registry, ft);
    if (screen && screen->error) return core::unexpected(*screen->error);
    if (registry.ctx().get<RunControl>().stop) break;
    stats.frame_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  stats.frames = frame;
  return stats;
}

}  // namespace engine::scene
