#pragma once
// A pose is a value: local translation and rotation for every joint (SoA).

#include <engine/anim/glm.hpp>
#include <engine/anim/skeleton.hpp>

#include <vector>

namespace engine::anim {

struct Pose {
  std::vector<glm::vec3> local_positions;
  std::vector<glm::quat> local_rotations;

  std::size_t size() const { return local_rotations.size(); }
  /// The skeleton's rest pose.
  static Pose rest(const Skeleton& skeleton);
};

/// Global (model-space) joint positions and rotations from a local pose: one forward loop,
/// valid because parents precede children. Outputs must have skeleton.size() elements.
void forward_kinematics(std::span<glm::vec3> global_positions, std::span<glm::quat> global_rotations,
                        const Skeleton& skeleton, const Pose& pose);

/// Global positions only (convenience).
std::vector<glm::vec3> global_positions(const Skeleton& skeleton, const Pose& pose);

/// Interpolates two poses: positions linearly, rotations by shortest-path slerp. t in [0, 1].
Pose pose_lerp(const Pose& a, const Pose& b, float t);

}  // namespace engine::anim
