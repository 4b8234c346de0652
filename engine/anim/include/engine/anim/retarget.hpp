#pragma once
// Retargeting a database clip (CMU, Bandai, DeepMimic, glTF: any rig the humanoid mapping knows)
// onto a character's skeleton. Both rigs are reduced to the 15-joint body; the character's
// pelvis takes the source pelvis's orientation (a frame from the hips and the spine), and each
// limb and spine bone of the character is swung, parent first, so it points where the source's
// bone points. Matching directions rather than rotations makes rest-pose differences (T-pose vs
// A-pose, Bandai's bones along local X) irrelevant. Root motion is scaled by the ratio of leg
// lengths and re-based so the clip starts at the character's position and heading: it neither
// teleports nor spins at the transition.

#include <engine/anim/body_map.hpp>
#include <engine/anim/clip.hpp>
#include <engine/core/result.hpp>

namespace engine::anim {

struct RetargetOptions {
  glm::vec3 origin{0.0f};   ///< where the character stands (floor position of its pelvis) at the start
  float heading_rad = 0.0f; ///< the character's facing at the start, about +y (0 = facing +z)
  double fps = 0.0;         ///< output rate (0: the source's)
};

struct Retargeter {
  Skeleton target;
  BodyMapping target_map;
  int target_pelvis = -1;
};

core::Result<Retargeter> retarget_prepare(const Skeleton& target);

/// The source clip as a clip on the target skeleton.
core::Result<Clip> retarget_clip(const Retargeter& rt, const Clip& source, const RetargetOptions& options = {});

/// Facing of a body (about +y; 0 = facing +z) from its hips and shoulders.
float body_heading(const std::array<glm::vec3, kBodyJoints>& body);

}  // namespace engine::anim
