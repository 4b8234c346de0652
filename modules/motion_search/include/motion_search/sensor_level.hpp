#pragma once
// Which way is up for the sensor: a Kinect on a shelf looks down at the performer, one on the
// floor looks up, and a body stream in its coordinates leans with it. The database's clips stand
// on a level floor, so a stream from a tilted sensor is turned level before its features are
// taken (QueryOptions::level_sensor). The vertical is read from the body: in the frames where a
// person stands upright on both straight legs, thighs parallel and the trunk in line with them,
// the line from the hips to the neck is the gravity line. A sensor's tilt leans the whole body
// alike; a bow or a stoop bends the trunk against the legs and is not taken for one. The trunk,
// not the legs: the Kinect SDK's legs lean towards the sensor by 6-14 degrees where its trunks
// stand within 3 (docs/RETRIEVAL.md, "A tilted sensor").
//
// Small tilts are left alone: the real recordings' sensors are within a few degrees of level and
// tilted training copies changed nothing on them; a stream is turned only when its measured tilt
// reaches SensorLevelOptions::min_tilt_deg.

#include <engine/anim/body.hpp>

#include <glm/glm.hpp>

#include <cstddef>
#include <optional>
#include <span>

namespace motion_search {

struct SensorLevelOptions {
  double min_tilt_deg = 10.0;   ///< a measured tilt under this is left alone (applies() is false)
  double max_tilt_deg = 40.0;   ///< a frame whose trunk leans further from +y is not used (not standing, or beyond levelling)
  std::size_t min_frames = 15;  ///< upright frames needed for an estimate (half a second at 30 Hz)
  double straight_knee_deg = 155.0;  ///< hip-knee-foot angle of a straight leg
  double parallel_thighs_deg = 15.0; ///< the two thighs within this of each other
  double upright_trunk_deg = 10.0;   ///< hips-to-neck within this of the thighs (not bowing, leaning or stooping)
};

/// The sensor's vertical as measured from a performer.
struct SensorLevel {
  glm::vec3 up{0, 1, 0};       ///< the world's up in the sensor's coordinates (unit)
  double tilt_deg = 0;         ///< angle between `up` and the sensor's +y
  std::size_t frames_used = 0; ///< standing frames the estimate came from
  bool applies = false;        ///< tilt_deg reached min_tilt_deg: streams are turned level

  /// The rotation that takes `up` to +y (the smallest one), identity when !applies (and for an
  /// `up` of -y, which has no smallest one; the estimate never gives it: max_tilt_deg).
  glm::mat3 rotation() const;
};

/// The median vertical over the standing frames (both knees straight, thighs parallel, the trunk
/// in line with them, within max_tilt_deg of +y). Nothing when fewer than min_frames frames stand that way.
std::optional<SensorLevel> sensor_level_estimate(std::span<const engine::anim::BodyFrame> frames,
                                                 const SensorLevelOptions& options = {});

/// Every joint position turned by level.rotation() (about the sensor's origin); confidences,
/// times and weights kept. Frames are copied into `out` (reused).
void level_frames(std::span<const engine::anim::BodyFrame> frames, const SensorLevel& level,
                  std::vector<engine::anim::BodyFrame>& out);

}  // namespace motion_search
