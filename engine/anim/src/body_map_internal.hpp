#pragma once
// Shared between the name mapping (body_map.cpp) and the structure mapping
// (body_map_structure.cpp).

#include <engine/anim/skeleton.hpp>

#include <vector>

namespace engine::anim::detail {

/// The spine joint (on the path from the hips' common ancestor to the neck) whose rest position
/// is nearest the midpoint of hip centre and neck: NiTE's torso is the middle of the trunk.
/// -1 when the hips have no common ancestor.
int body_pick_torso(const Skeleton& s, int neck, int lhip, int rhip, const std::vector<glm::vec3>& rest);

}  // namespace engine::anim::detail
