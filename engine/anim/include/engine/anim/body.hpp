#pragma once
// The 15-joint body of OpenNI2/NiTE2 (paper Fig. 1), the unit every sensor and every database
// clip is reduced to, and a body stream: timestamped 15-joint frames with per-joint confidence
// (see ../shared/formats/body-stream.md for the file form).

#include <engine/anim/glm.hpp>

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace engine::anim {

/// NiTE2 order, which is also the column order of body stream files. Left/right are the subject's own.
enum class BodyJoint : std::uint8_t {
  head, neck, left_shoulder, right_shoulder, left_elbow, right_elbow, left_hand, right_hand,
  torso, left_hip, right_hip, left_knee, right_knee, left_foot, right_foot,
};
inline constexpr std::size_t kBodyJoints = 15;

std::string_view body_joint_name(BodyJoint j);
inline std::string_view body_joint_name(std::size_t j) { return body_joint_name(BodyJoint(j)); }
std::optional<BodyJoint> body_joint_parse(std::string_view name);
/// The mirror-image joint (left_hand <-> right_hand; head, neck, torso map to themselves).
BodyJoint body_joint_mirror(BodyJoint j);
/// Bones for drawing a body (parent, child) pairs.
std::span<const std::pair<BodyJoint, BodyJoint>> body_bones();

struct BodyFrame {
  double time_s = 0.0;
  std::array<glm::vec3, kBodyJoints> positions{};  ///< metres; meaningless where confidence is 0
  std::array<float, kBodyJoints> confidence{};     ///< [0, 1]; NiTE gives 0, 0.5, 1
  float weight = 1.0f;                             ///< searcher's time-axis confidence, [0, 1]

  glm::vec3& operator[](BodyJoint j) { return positions[std::size_t(j)]; }
  const glm::vec3& operator[](BodyJoint j) const { return positions[std::size_t(j)]; }
  float conf(BodyJoint j) const { return confidence[std::size_t(j)]; }
};

struct BodyStream {
  std::vector<std::pair<std::string, std::string>> meta;  ///< provenance ("source", "fps", "label", ...)
  std::vector<BodyFrame> frames;

  /// First value for a meta key, or empty.
  std::string meta_value(std::string_view key) const;
  void set_meta(std::string key, std::string value);
  double duration_s() const { return frames.size() > 1 ? frames.back().time_s - frames.front().time_s : 0.0; }
};

}  // namespace engine::anim
