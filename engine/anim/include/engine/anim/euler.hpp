#pragma once
// Euler angles in a named axis order, as mocap files write them. "ZYX" means the rotation
// matrix is Rz * Ry * Rx (each channel applied in the order listed, to column vectors).

#include <engine/anim/glm.hpp>

#include <array>

namespace engine::anim {

/// axes: three of 'X','Y','Z' (any order); degrees: angles in that order.
glm::quat euler_to_quat(const std::array<char, 3>& axes, const glm::vec3& degrees);
/// Inverse of euler_to_quat for the same axis order (degrees).
glm::vec3 quat_to_euler(const std::array<char, 3>& axes, const glm::quat& q);

}  // namespace engine::anim
