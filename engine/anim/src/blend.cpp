#include <engine/anim/blend.hpp>

#include <algorithm>
#include <cmath>

namespace engine::anim {
namespace {

// Critically damped spring towards 0 (Holden, "Spring-It-On"): y = 2 ln2 / halflife / 2.
void decay_spring(glm::vec3& x, glm::vec3& v, float halflife, float dt) {
  const float y = (4.0f * 0.69314718f) / (halflife + 1e-5f) / 2.0f;
  const glm::vec3 j1 = v + x * y;
  const float eydt = std::exp(-y * dt);
  x = eydt * (x + j1 * dt);
  v = eydt * (v - j1 * y * dt);
}

glm::quat abs_quat(glm::quat q) { return q.w < 0.0f ? -q : q; }

}  // namespace

glm::vec3 quat_to_scaled_axis(const glm::quat& qin) {
  glm::quat q = abs_quat(glm::normalize(qin));
  glm::vec3 axis(q.x, q.y, q.z);
  float s = glm::length(axis);
  if (s < 1e-8f) return 2.0f * axis;
  float angle = 2.0f * std::atan2(s, q.w);
  return axis / s * angle;
}

glm::quat quat_from_scaled_axis(const glm::vec3& v) {
  float angle = glm::length(v);
  if (angle < 1e-8f) return glm::normalize(glm::quat(1.0f, 0.5f * v.x, 0.5f * v.y, 0.5f * v.z));
  return glm::angleAxis(angle, v / angle);
}

void inertialize_transition(InertializeState& s, const Pose& src, const Pose& src_prev, const Pose& dst, const Pose& dst_prev,
                            float dt) {
  const std::size_t n = dst.size();
  ENGINE_ASSERT(src.size() == n && src_prev.size() == n && dst_prev.size() == n, "inertialize: pose sizes differ");
  s.position_offset.resize(n);
  s.position_velocity.resize(n);
  s.rotation_offset.resize(n);
  s.rotation_velocity.resize(n);
  const float inv_dt = dt > 0.0f ? 1.0f / dt : 0.0f;
  for (std::size_t j = 0; j < n; ++j) {
    // offsets where the character is now vs where the new clip starts, and their rates
    s.position_offset[j] = src.local_positions[j] - dst.local_positions[j];
    glm::vec3 src_vel = (src.local_positions[j] - src_prev.local_positions[j]) * inv_dt;
    glm::vec3 dst_vel = (dst.local_positions[j] - dst_prev.local_positions[j]) * inv_dt;
    s.position_velocity[j] = src_vel - dst_vel;
    s.rotation_offset[j] = quat_to_scaled_axis(src.local_rotations[j] * glm::inverse(dst.local_rotations[j]));
    glm::vec3 src_av = quat_to_scaled_axis(src.local_rotations[j] * glm::inverse(src_prev.local_rotations[j])) * inv_dt;
    glm::vec3 dst_av = quat_to_scaled_axis(dst.local_rotations[j] * glm::inverse(dst_prev.local_rotations[j])) * inv_dt;
    s.rotation_velocity[j] = src_av - dst_av;
  }
}

Pose inertialize_update(InertializeState& s, const Pose& dst, float halflife_s, float dt) {
  Pose out = dst;
  if (!s.active()) return out;
  ENGINE_ASSERT(s.position_offset.size() == dst.size(), "inertialize_update: pose size differs from the transition");
  for (std::size_t j = 0; j < dst.size(); ++j) {
    decay_spring(s.position_offset[j], s.position_velocity[j], halflife_s, dt);
    decay_spring(s.rotation_offset[j], s.rotation_velocity[j], halflife_s, dt);
    out.local_positions[j] = dst.local_positions[j] + s.position_offset[j];
    out.local_rotations[j] = glm::normalize(quat_from_scaled_axis(s.rotation_offset[j]) * dst.local_rotations[j]);
  }
  return out;
}

float crossfade_weight(float t_s, float duration_s) {
  if (duration_s <= 0.0f) return 1.0f;
  float x = std::clamp(t_s / duration_s, 0.0f, 1.0f);
  return x * x * (3.0f - 2.0f * x);
}

}  // namespace engine::anim
