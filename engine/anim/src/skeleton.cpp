#include <engine/anim/skeleton.hpp>

#include <cmath>
#include <unordered_set>

namespace engine::anim {

core::Result<Skeleton> Skeleton::create(SkeletonDesc desc) {
  const std::size_t n = desc.names.size();
  if (n == 0) return core::fail(core::ErrorCode::invalid_argument, "skeleton: no joints");
  if (desc.parents.size() != n || desc.offsets.size() != n)
    return core::fail(core::ErrorCode::invalid_argument, "skeleton: {} names but {} parents and {} offsets", n,
                      desc.parents.size(), desc.offsets.size());
  if (desc.rest_rotations.empty()) desc.rest_rotations.assign(n, glm::quat(1, 0, 0, 0));
  if (desc.end_sites.empty()) desc.end_sites.assign(n, std::nullopt);
  if (desc.rest_rotations.size() != n || desc.end_sites.size() != n)
    return core::fail(core::ErrorCode::invalid_argument, "skeleton: rest rotations / end sites size mismatch");
  std::unordered_set<std::string> seen;
  for (std::size_t i = 0; i < n; ++i) {
    if (desc.names[i].empty()) return core::fail(core::ErrorCode::invalid_argument, "skeleton: joint {} has no name", i);
    if (!seen.insert(desc.names[i]).second)
      return core::fail(core::ErrorCode::invalid_argument, "skeleton: duplicate joint name '{}'", desc.names[i]);
    int p = desc.parents[i];
    if (p >= int(i) || p < -1)
      return core::fail(core::ErrorCode::invalid_argument, "skeleton: joint '{}' (index {}) has parent {} (must be < {})",
                        desc.names[i], i, p, i);
    const glm::vec3& o = desc.offsets[i];
    if (!std::isfinite(o.x) || !std::isfinite(o.y) || !std::isfinite(o.z))
      return core::fail(core::ErrorCode::invalid_argument, "skeleton: joint '{}' has a non-finite offset", desc.names[i]);
    desc.rest_rotations[i] = glm::normalize(desc.rest_rotations[i]);
  }
  Skeleton s;
  s.names_ = std::move(desc.names);
  s.parents_ = std::move(desc.parents);
  s.offsets_ = std::move(desc.offsets);
  s.rest_rotations_ = std::move(desc.rest_rotations);
  s.end_sites_ = std::move(desc.end_sites);
  return s;
}

int Skeleton::find(std::string_view name) const {
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (names_[i] == name) return int(i);
  return -1;
}

std::vector<int> Skeleton::children(std::size_t joint) const {
  std::vector<int> out;
  for (std::size_t i = joint + 1; i < parents_.size(); ++i)
    if (parents_[i] == int(joint)) out.push_back(int(i));
  return out;
}

bool Skeleton::is_ancestor(int ancestor, int joint) const {
  for (int j = joint; j >= 0; j = parents_[std::size_t(j)])
    if (j == ancestor) return true;
  return false;
}

}  // namespace engine::anim
