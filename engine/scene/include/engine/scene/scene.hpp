#pragma once
// The scene in the schedule: one install call adds the phases "frame" (after "animation") and
// "present" (after "render") and every scene system in them, and scene::run is the frame loop.
//
//   animation phase "scene.puppets"    live bodies retargeted onto their characters
//                   "scene.animation"  ClipPlayers advance (update_animation)
//                   "scene.skeletons"  SkeletonOverlays take their body's newest frame
//                   "scene.traces"     MotionTraces record
//   frame, render and present phases: see screen.hpp
//
// Install the scene before adding an app's own render systems, so they draw into an open frame.

#include <engine/ecs/registry.hpp>
#include <engine/ecs/schedule.hpp>
#include <engine/scene/clip_player.hpp>
#include <engine/scene/drawable.hpp>
#include <engine/scene/inputs.hpp>
#include <engine/scene/puppet.hpp>
#include <engine/scene/rig.hpp>
#include <engine/scene/screen.hpp>
#include <engine/scene/trace.hpp>

namespace engine::scene {

/// The loop's state (registry ctx): a system sets `stop` to end the run; the frame that sets
/// it is not drawn.
struct RunControl {
  bool stop = false;
  int frame = 0;  ///< the frame being run, from 0
};

core::Status install(ecs::Registry& registry, ecs::Schedule& schedule);

struct RunOptions {
  int max_frames = 0;          ///< 0: until a system stops the run or the window closes
  double dt_s = 1.0 / 30.0;    ///< fixed step (the same frames headless and windowed)
  int quit_key = 256;          ///< GLFW key that closes a window (Esc)
};

struct RunStats {
  int frames = 0;                 ///< frames run to the end
  std::vector<double> frame_ms;   ///< wall time of each (schedule.run)
};

/// Runs the schedule frame after frame: window events, then every phase; ends at max_frames,
/// when the window closes or quit_key is down, or when RunControl::stop is set; an error when a
/// render step failed (Screen::error).
core::Result<RunStats> run(ecs::Registry& registry, ecs::Schedule& schedule, const RunOptions& options = {});

}  // namespace engine::scene
