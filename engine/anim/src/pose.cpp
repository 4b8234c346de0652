#include <engine/anim/pose.hpp>

namespace engine::anim {

Pose Pose::rest(const Skeleton& skeleton) {
  Pose p;
  p.local_positions.assign(skeleton.offsets().begin(), skeleton.offsets().end());
  p.local_rotations.assign(skeleton.rest_rotations().begin(), skeleton.rest_rotations().end());
  return p;
}

void forward_kinematics(std::span<glm::vec3> global_positions, std::span<glm::quat> global_rotations,
                        const Skeleton& skeleton, const Pose& pose) {
  const std::size_t n = skeleton.size();
  ENGINE_ASSERT(pose.size() == n && pose.local_positions.size() == n, "pose does not match skeleton");
  ENGINE_ASSERT(global_positions.size() >= n && global_rotations.size() >= n, "FK output too small");
  auto parents = skeleton.parents();
  for (std::size_t i = 0; i < n; ++i) {
    int p = parents[i];
    if (p < 0) {
      global_positions[i] = pose.local_positions[i];
      global_rotations[i] = pose.local_rotations[i];
    } else {
      auto pi = std::size_t(p);
      global_positions[i] = global_positions[pi] + global_rotations[pi] * pose.local_positions[i];
      global_rotations[i] = global_rotations[pi] * pose.local_rotations[i];
    }
  }
}

std::vector<glm::vec3> global_positions(const Skeleton& skeleton, const Pose& pose) {
  std::vector<glm::vec3> pos(skeleton.size());
  std::vector<glm::quat> rot(skeleton.size());
  forward_kinematics(pos, rot, skeleton, pose);
  return pos;
}

Pose pose_lerp(const Pose& a, const Pose& b, float t) {
  ENGINE_ASSERT(a.size() == b.size(), "pose_lerp: size mismatch");
  Pose out;
  out.local_positions.resize(a.size());
  out.local_rotations.resize(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    out.local_positions[i] = glm::mix(a.local_positions[i], b.local_positions[i], t);
    glm::quat qb = b.local_rotations[i];
    if (glm::dot(a.local_rotations[i], qb) < 0.0f) qb = -qb;  // shortest path
    out.local_rotations[i] = glm::normalize(glm::slerp(a.local_rotations[i], qb, t));
  }
  return out;
}

}  // namespace engine::anim
