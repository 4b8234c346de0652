#pragma once
// Playing clips on a character. A ClipPlayer holds the clip (retargeted, in the rig's cache),
// the playback time, the re-basing that puts the clip where the character stands facing where
// it faces, and the inertialization state of the last transition. Starting a clip records the
// offset from the character's current pose once; update_animation decays it (half-life
// `halflife_s`) while advancing, and loops a clip from its start, re-based to where it ended.

#include <engine/anim/blend.hpp>
#include <engine/core/time.hpp>
#include <engine/ecs/registry.hpp>
#include <engine/scene/drawable.hpp>

namespace engine::scene {

struct ClipPlayer {
  std::string clip_name;
  const anim::Clip* clip = nullptr;  ///< in the rig's cache (null: nothing playing)
  double time_s = 0.0;
  glm::quat rebase_rot{1, 0, 0, 0};
  glm::vec3 rebase_pos{0.0f};
  anim::InertializeState blend;
  float halflife_s = 0.12f;
  std::uint64_t plays = 0;           ///< clips started so far
};

/// The clip's pose at t, re-based (no blending).
anim::Pose clip_player_sample(const ClipPlayer& player, double t_s);

/// Starts `clip` at offset_s (clamped to the clip) on a character posed as `drawable`: re-based
/// so the clip's frame there stands where the character stands and faces where it faces, and
/// blended in by inertialization from its current pose and velocity (none when not yet posed).
void clip_player_start(ClipPlayer& player, const Drawable& drawable, const CharacterRig& rig, std::string name,
                       const anim::Clip& clip, double offset_s);

/// Advances by dt_s, writing the blended pose into the drawable.
void clip_player_advance(ClipPlayer& player, Drawable& drawable, const CharacterRig& rig, double dt_s);

/// Plays the clip `name` on the entity (which holds a Drawable; a ClipPlayer is added when it
/// has none): retargets source() onto its rig on first use, then clip_player_start.
core::Status play_clip(ecs::Registry& registry, ecs::Entity character, const std::string& name, double offset_s,
                       const ClipSource& source);

/// Animation phase: every ClipPlayer advances its Drawable by t.dt_s.
void update_animation(ecs::Registry& registry, const core::FrameTime& t);

}  // namespace engine::scene
