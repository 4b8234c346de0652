#pragma once
// An immutable joint hierarchy: names, parents (parent < child, checked once at creation) and
// the rest pose as local offsets and rotations. Units are metres, +y up.

#include <engine/anim/glm.hpp>
#include <engine/core/result.hpp>

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace engine::anim {

struct SkeletonDesc {
  std::vector<std::string> names;
  std::vector<int> parents;                 ///< -1 for a root; otherwise < own index
  std::vector<glm::vec3> offsets;           ///< rest local translation (metres)
  std::vector<glm::quat> rest_rotations;    ///< rest local rotation; identity when empty
  std::vector<std::optional<glm::vec3>> end_sites;  ///< BVH "End Site" offsets (tip of a leaf); optional
};

class Skeleton {
 public:
  Skeleton() = default;
  /// Validates names (unique, non-empty), parents (< child), sizes, finite offsets.
  static core::Result<Skeleton> create(SkeletonDesc desc);

  std::size_t size() const { return names_.size(); }
  bool empty() const { return names_.empty(); }
  const std::vector<std::string>& names() const { return names_; }
  const std::string& name(std::size_t joint) const { return names_[joint]; }
  std::span<const int> parents() const { return parents_; }
  int parent(std::size_t joint) const { return parents_[joint]; }
  std::span<const glm::vec3> offsets() const { return offsets_; }
  std::span<const glm::quat> rest_rotations() const { return rest_rotations_; }
  const std::optional<glm::vec3>& end_site(std::size_t joint) const { return end_sites_[joint]; }
  /// Index of the joint with this exact name, or -1.
  int find(std::string_view name) const;
  /// Children of a joint, in index order.
  std::vector<int> children(std::size_t joint) const;
  /// True when `ancestor` is on the path from `joint` to its root (a joint is its own ancestor).
  bool is_ancestor(int ancestor, int joint) const;

 private:
  std::vector<std::string> names_;
  std::vector<int> parents_;
  std::vector<glm::vec3> offsets_;
  std::vector<glm::quat> rest_rotations_;
  std::vector<std::optional<glm::vec3>> end_sites_;
};

}  // namespace engine::anim
