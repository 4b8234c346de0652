#pragma once
// A drawable character: which rig, its current pose (and the previous one, for the velocity an
// inertialized transition starts from) and where it stands. Clip players and puppets write the
// pose; draw_models reads it.

#include <engine/render/renderer.hpp>
#include <engine/scene/rig.hpp>

#include <vector>

namespace engine::scene {

struct Drawable {
  RigId rig = 0;
  anim::Pose pose, prev_pose;         ///< local joint transforms on the rig's skeleton
  bool posed = false;                 ///< false: the model's own node transforms (rest)
  glm::mat4 transform{1.0f};          ///< the pose's space in the world (root motion is in the pose)
  /// Empty, or one factor per skeleton joint: that joint's node is scaled by it, mesh and
  /// everything below it included (a bigger head, longer arms; the depth tracker's training
  /// bodies). drawable_body follows it.
  std::vector<float> joint_scale;
  /// Empty, or one factor per skeleton joint: the mesh skinned to that joint is made this much
  /// thicker across its bone (the directions perpendicular to the bone to its children, or, for a
  /// joint without children, to it from its parent), its length, its joint and every other joint
  /// unchanged (thinner or heavier arms, a wider trunk, a head with hair). The body drawable_body
  /// gives does not move; drawable_bounds does not widen with it (framing only).
  std::vector<float> joint_girth;
  render::DrawOptions options;
  bool visible = true;
};

/// Node globals and joint palettes of the drawable (its pose written into the model's nodes,
/// placed by its transform).
render::ModelPose drawable_matrices(const CharacterRig& rig, const Drawable& drawable);

/// World bounds of the drawable's meshes in `matrices` (from drawable_matrices).
void drawable_bounds(const CharacterRig& rig, const render::ModelPose& matrices, glm::vec3& lo, glm::vec3& hi);

/// The drawable's 15-joint body in the world.
std::array<glm::vec3, anim::kBodyJoints> drawable_body(const CharacterRig& rig, const Drawable& drawable);

}  // namespace engine::scene
