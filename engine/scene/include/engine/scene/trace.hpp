#pragma once
// A record of what characters did, frame by frame, for tests and offline checks: the 15-joint
// body in the world, the clip playing (and how many have started), the body frame a puppet
// shows. Saved as JSON ({"traces": [{"name", "samples": [...]}]}).

#include <engine/core/result.hpp>
#include <engine/core/time.hpp>
#include <engine/ecs/registry.hpp>
#include <engine/anim/body.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace engine::scene {

struct TraceSample {
  double time_s = 0.0;
  std::array<glm::vec3, anim::kBodyJoints> body{};  ///< world, metres
  std::string clip;                 ///< ClipPlayer: the clip playing
  double clip_time_s = -1.0;
  std::uint64_t plays = 0;          ///< ClipPlayer::plays
  double body_time_s = -1.0;        ///< BodyPuppet: the body frame shown (frame clock)
  double input_started_s = -1.0;    ///< BodyPuppet: when its body's playlist entry started (frame clock)
  std::string body_source;
  std::uint64_t performances = 0;   ///< BodyPuppet::performances
};

struct MotionTrace {
  std::string name;
  std::vector<TraceSample> samples;
};

/// Appends a sample to every MotionTrace on a Drawable (end of the animation phase).
void update_motion_traces(ecs::Registry& registry, const core::FrameTime& t);

/// Every MotionTrace of the world as one JSON file (atomic).
core::Status motion_traces_save(ecs::Registry& registry, const std::filesystem::path& path);

}  // namespace engine::scene
