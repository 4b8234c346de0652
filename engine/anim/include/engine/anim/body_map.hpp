#pragma once
// Mapping any imported skeleton onto the 15-joint body. Automatic for CMU (MotionBuilder, DAZ
// and raw ASF names), Bandai Namco, DeepMimic, Mixamo-style and VRM humanoid names; overridable
// by a small map file of `body_joint = skeleton_joint [x y z]` lines (the optional offset is in
// the skeleton joint's local frame, metres). The torso, when no joint is called so, is the spine
// joint nearest the middle of hips and neck.

#include <engine/anim/body.hpp>
#include <engine/anim/clip.hpp>
#include <engine/anim/skeleton.hpp>
#include <engine/core/result.hpp>

#include <array>
#include <filesystem>
#include <string>

namespace engine::anim {

struct BodyJointSource {
  int joint = -1;                  ///< skeleton joint index
  glm::vec3 local_offset{0.0f};    ///< point in that joint's frame (e.g. head centre above the neck)
};

struct BodyMapping {
  std::array<BodyJointSource, kBodyJoints> sources{};
};

/// Automatic mapping; the error lists every body joint it could not map.
core::Result<BodyMapping> body_map_auto(const Skeleton& skeleton);

/// Parses a map file's text (`head = Head`, `head = neck 0 0.2 0`, `# comments`); joints not
/// named keep their automatic mapping when `base` is given, else are errors.
core::Result<BodyMapping> body_map_parse(std::string_view text, const std::string& file_name, const Skeleton& skeleton,
                                         const BodyMapping* base);
core::Result<BodyMapping> body_map_load(const std::filesystem::path& path, const Skeleton& skeleton);

/// The 15 body positions of one pose given global joint transforms.
std::array<glm::vec3, kBodyJoints> body_positions(const BodyMapping& mapping, std::span<const glm::vec3> global_positions,
                                                  std::span<const glm::quat> global_rotations);

/// A whole clip as a body stream (every joint confidence 1), at the clip's own frame rate.
BodyStream clip_to_body_stream(const Clip& clip, const BodyMapping& mapping);

/// Standing height in metres: head to the lower foot plus the foot's height above the floor,
/// measured along the bones of the rest pose (valid whatever rest pose the rig uses: T, A, or
/// Bandai's bones-along-X).
double body_standing_height(const Skeleton& skeleton, const BodyMapping& mapping);

}  // namespace engine::anim
