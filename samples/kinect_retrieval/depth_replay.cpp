#include "depth_replay.hpp"

#include <engine/anim/retarget.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/scene/depth_render.hpp>
#include <engine/scene/rig.hpp>
#include <engine/bodytrack/tracker.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/text.hpp>
#include <engine/core/time.hpp>
#include <motion_search/module.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace kinect_retrieval {

using namespace engine;

core::Result<std::vector<bodytrack::DepthFrame>> depth_replay_render(const std::filesystem::path& clip_path,
                                                                     const std::filesystem::path& character,
                                                                     const render::RendererDesc& desc) {
  ENGINE_TRY(clips, assets::motion_load(clip_path));
  ENGINE_TRY(rig, scene::rig_load(character));
  auto renderer = scene::DepthRenderer::create(bodytrack::DepthIntrinsics::kinect_v1(640, 480), desc);
  if (!renderer) return core::fail(renderer.error().code, "--depth-replay: {}", renderer.error().message);
  ENGINE_TRY(model, (*renderer)->add_rig(rig));
  ENGINE_TRY(clip, scene::rig_clip(rig, clip_path.string(), [&]() -> core::Result<anim::Clip> { return clips.front(); }));
  if (clip->frames() == 0) return core::fail(core::ErrorCode::invalid_argument, "{}: the clip has no frames", clip_path.string());
  // a Kinect stays where it was put: 2.4 m in front of where the performer starts, 0.9 m up,
  // aimed at their torso (the tracker's working range and a player's usual distance)
  scene::SensorPlacement placement;
  const std::size_t step = std::max<std::size_t>(1, std::size_t(std::lround(clip->fps / 30.0)));
  std::vector<bodytrack::DepthFrame> frames;
  for (std::size_t f = 0; f < clip->frames(); f += step) {
    scene::Drawable d;
    d.posed = true;
    d.pose = clip->pose(f);
    if (f == 0) {
      const auto body = scene::drawable_body(rig, d);
      const glm::vec3 torso = body[std::size_t(anim::BodyJoint::torso)];
      const float heading = anim::body_heading(body);
      placement.eye = glm::vec3(torso.x + 2.4f * std::sin(heading), 0.9f, torso.z + 2.4f * std::cos(heading));
      placement.target = torso;
    }
    ENGINE_TRY(shot, (*renderer)->render(model, rig, d, placement));
    shot.depth.time_s = double(f) / clip->fps;
    frames.push_back(std::move(shot.depth));
  }
  return frames;
}

core::Result<motion_search::MotionIndex> tracked_index_load_or_build(const std::filesystem::path& index_path,
                                                                    const std::filesystem::path& clips_dir,
                                                                    const std::filesystem::path& tracker_model,
                                                                    const render::RendererDesc& desc,
                                                                    const std::function<void(const std::string&)>& building,
                                                                    bool* built, std::string* warning) {
  // the tracker model is part of what the copies are made from: a cache made with another is rebuilt
  ENGINE_TRY(model_bytes, core::read_file(tracker_model));
  motion_search::IndexRecipe recipe;
  recipe.made_from = fmt::format("tracked copies by tracker model {:016x}", core::fnv1a64(model_bytes));
  recipe.building = building;
  recipe.prepare = [&](std::vector<motion_search::ClipSource>& sources) -> core::Status {
    bodytrack::TrackerOptions options;
    options.detect_by_motion = true;  // as the sensor sources track
    ENGINE_TRY(tracker, bodytrack::BodyTracker::load(tracker_model, options));
    ENGINE_TRY(rig, scene::rig_load(core::assets_dir() / "characters" / "humanoid.glb"));  // the tracker's training character
    auto renderer = scene::DepthRenderer::create(bodytrack::DepthIntrinsics::kinect_v1(320, 240), desc);
    if (!renderer) return core::fail(renderer.error().code, "the tracked index: {}", renderer.error().message);
    ENGINE_TRY(model, (*renderer)->add_rig(rig));
    std::mt19937_64 rng(992);
    const double t0 = core::monotonic_seconds();
    // a build of minutes says how far it has come (one line each tenth of the way)
    const std::size_t n = sources.size(), step = std::max<std::size_t>(1, (n + 9) / 10);
    for (std::size_t i = 0; i < n; ++i) {
      auto& src = sources[i];
      auto copies = scene::tracked_copies(**renderer, model, rig, src.path + "|" + src.clip.name, src.clip, tracker, scene::kTrackedCopyScales, rng);
      if (!copies) return core::fail(copies.error().code, "{}: {}", src.path, copies.error().message);
      src.sensed = std::move(*copies);
      if ((i + 1) % step == 0 || i + 1 == n)
        std::fprintf(stderr, "kinect_retrieval: tracked copies of %zu of %zu clips (%.0f s)\n", i + 1, n, core::monotonic_seconds() - t0);
    }
    return {};
  };
  return motion_search::index_load_or_build(index_path, clips_dir, built, warning, recipe);
}

}  // namespace kinect_retrieval
