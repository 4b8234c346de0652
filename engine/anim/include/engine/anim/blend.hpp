#pragma once
// Transitions between poses. Inertialization (Holden's Motion-Matching spring.h): at the transition
// record the offset between where the character is and where the new clip starts (positions and
// rotations, with their velocities) once; every update decays that offset with a critically damped
// spring of a given half-life and adds it to the new clip's pose. The character never jumps, and it
// converges to the new clip. Crossfade (a smoothstep-weighted slerp over a duration) is the option.

#include <engine/anim/pose.hpp>

#include <vector>

namespace engine::anim {

struct InertializeState {
  std::vector<glm::vec3> position_offset, position_velocity;
  std::vector<glm::vec3> rotation_offset, rotation_velocity;  ///< scaled angle-axis (radians)
  bool active() const { return !position_offset.empty(); }
};

/// Records the offset from the source pose (and its velocity, from its previous frame dt ago) to
/// the destination pose (and its velocity). Poses must have the same joint count.
void inertialize_transition(InertializeState& state, const Pose& src, const Pose& src_prev, const Pose& dst,
                            const Pose& dst_prev, float dt);

/// Decays the offset by dt with the half-life and returns dst plus the remaining offset.
Pose inertialize_update(InertializeState& state, const Pose& dst, float halflife_s, float dt);

/// Crossfade weight at time t of a transition lasting duration_s (smoothstep, 0..1).
float crossfade_weight(float t_s, float duration_s);

/// Rotation as scaled angle-axis and back (shortest path).
glm::vec3 quat_to_scaled_axis(const glm::quat& q);
glm::quat quat_from_scaled_axis(const glm::vec3& v);

}  // namespace engine::anim
