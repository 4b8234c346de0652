#pragma once
// Mapping any imported skeleton onto the 15-joint body. Automatic for CMU (MotionBuilder, DAZ
// and raw ASF names), Bandai Namco, DeepMimic, Mixamo-style and VRM humanoid names; overridable
// by a small map file of `body_joint = skeleton_joint [x y z]` lines (the optional offset is in
// the skeleton joint's local frame, metres). The torso, when no joint is called so, is the spine
// joint nearest the middle of hips and neck.
//
// Names come first. When they leave body joints unmapped (generic names such as CesiumMan's
// "leg_joint_L_2", or "j0".."jN"), the skeleton's structure in its rest pose maps them
// (body_map_structure): the hips are the joint where two leg chains and a spine meet, the upper
// chest the spine joint where the two arms and the neck branch off, elbows/knees and
// wrists/ankles are picked along each chain by human segment proportions, and left/right come
// from the rest pose's geometry. A model without two legs, a spine and two arms (the Fox) is
// refused with one message saying what is missing. A map file stays the override.

#include <engine/anim/body.hpp>
#include <engine/anim/clip.hpp>
#include <engine/anim/skeleton.hpp>
#include <engine/core/result.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace engine::anim {

struct BodyJointSource {
  int joint = -1;                  ///< skeleton joint index
  glm::vec3 local_offset{0.0f};    ///< point in that joint's frame (e.g. head centre above the neck)
};

/// How a mapping was made (so a tool or a log line can say it).
enum class BodyMapMethod : std::uint8_t {
  names,                ///< every body joint found by its name
  structure,            ///< names failed: all from the skeleton's structure
  names_and_structure,  ///< names found some joints, the structure the rest
  map_file,             ///< a map file gave at least one joint
};
std::string_view body_map_method_name(BodyMapMethod method);

struct BodyMapping {
  std::array<BodyJointSource, kBodyJoints> sources{};
  BodyMapMethod method = BodyMapMethod::names;
  /// Per body joint, a bone named for it that is not on the body's chain (-1: none): an IK-driven
  /// foot or hand beside the leg or arm (RobotExpressive's FootL under its root bone). Meshes are
  /// skinned to it, so retargeting moves it with the chain's end (retarget.hpp).
  std::array<int, kBodyJoints> followers = make_no_followers();
  static constexpr std::array<int, kBodyJoints> make_no_followers() {
    std::array<int, kBodyJoints> a{};
    for (auto& v : a) v = -1;
    return a;
  }
};

/// Automatic mapping: by names, else (or for what names leave out) by structure. The error lists
/// every body joint names could not map and why the structure is not a humanoid's; `source`
/// (a file name), when given, starts the message.
core::Result<BodyMapping> body_map_auto(const Skeleton& skeleton, std::string_view source = {});

/// Mapping by the structure of the rest pose alone, ignoring names. Rules: "up" is the mean of
/// hips->upper chest and feet->hips (so rotated armature roots and scales do not matter); the
/// facing is the direction the toes point (the leg chains' joints beyond the ankles), or, for
/// feet without toes, glTF's convention (+z, or -y when +z is up as in a Z-up file); the
/// character's left is up x facing. The error says what is missing ("no joint where two legs
/// and a spine meet", "the spine is not upright against the legs: a four-legged animal?", ...).
core::Result<BodyMapping> body_map_structure(const Skeleton& skeleton);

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
