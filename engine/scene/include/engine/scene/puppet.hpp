#pragma once
// A character driven live by a performer's body: every frame the newest tracked body of an
// entity's input::BodyInput is retargeted onto the character (anim::retarget_body). A
// performance is placed once, from its first full body: the first at `origin`/`heading_rad`,
// each later one (the input's source changed) where the character stands then, facing where it
// faces, so a switch of performers never makes it jump. Frames without the hips and neck leave
// the pose as it was; bones the sensor lost keep their last rotation.

#include <engine/anim/retarget.hpp>
#include <engine/core/time.hpp>
#include <engine/ecs/registry.hpp>
#include <engine/input/body_source.hpp>

#include <optional>

namespace engine::scene {

struct BodyPuppet {
  ecs::Entity body;             ///< the entity holding the input::BodyInput
  glm::vec3 origin{0.0f};       ///< first performance: the pelvis floor point (in the drawable's space)
  float heading_rad = 0.0f;     ///< first performance: the facing (0 = +z)
  // state
  std::optional<anim::BodyPlacement> placement;
  const input::BodySource* placed_for = nullptr;  ///< the source the placement was measured on
  std::uint64_t performances = 0;                 ///< placements so far
  double body_time_s = -1.0;                      ///< time of the body frame the pose shows (-1: none yet)
  std::string body_source;                        ///< its source's description
  double input_started_s = -1.0;  ///< with a BodyPlaylist on the body: when that frame's entry started
};

/// Animation phase: every BodyPuppet with a Drawable takes its body's newest frame.
void update_puppets(ecs::Registry& registry, const core::FrameTime& t);

}  // namespace engine::scene
