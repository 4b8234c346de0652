#pragma once
// A depth frame as every depth sensor gives it: millimetres along the optical axis per pixel (0 =
// no reading), with the sensor's pinhole intrinsics. Two spaces, both metres with y up and z
// away from the sensor:
// - image space (depth_to_camera): x to the image's right, as the pixels lie;
// - body space, the engine's body convention (anim::BodyFrame; NiTE's, the Kinect simulator's,
//   the real datasets'): right-handed, so x to the image's left, and a performer facing the
//   sensor has their left hand at -x. body_from_image turns one into the other.
// The body tracker (tracker.hpp) reads these frames; the OpenNI2 and libfreenect sources
// (engine/input) and the renderer's depth pass (engine/scene/depth_render.hpp) make them.

#include <engine/anim/glm.hpp>
#include <engine/core/result.hpp>

#include <cstdint>
#include <vector>

namespace engine::bodytrack {

struct DepthIntrinsics {
  int width = 320, height = 240;
  float fx = 285.63f, fy = 285.63f;  ///< focal lengths in pixels (Kinect v1: 571.26 at 640x480)
  float cx = 159.5f, cy = 119.5f;    ///< principal point (pixel centres at integer + 0.5 is not used: pixel x is at x)

  /// Kinect v1 (and PrimeSense PS1080) intrinsics at this resolution: the VGA focal length scaled.
  static DepthIntrinsics kinect_v1(int width, int height);
  /// From fields of view in radians (what OpenNI2 reports for a stream).
  static DepthIntrinsics from_fov(int width, int height, float horizontal_fov, float vertical_fov);
};

struct DepthFrame {
  double time_s = 0.0;
  DepthIntrinsics intrinsics;
  std::vector<std::uint16_t> mm;  ///< width * height, row-major, top row first; 0 = no reading

  int width() const { return intrinsics.width; }
  int height() const { return intrinsics.height; }
  std::uint16_t at(int x, int y) const { return mm[std::size_t(y) * std::size_t(intrinsics.width) + std::size_t(x)]; }
};

/// The image-space point (metres) of pixel (u, v) at depth_mm.
glm::vec3 depth_to_camera(const DepthIntrinsics& k, float u, float v, float depth_mm);
/// The pixel an image-space point (metres, z > 0) projects to.
glm::vec2 camera_to_depth(const DepthIntrinsics& k, glm::vec3 p);
/// Image space to body space and back (the same mirror both ways).
inline glm::vec3 body_from_image(glm::vec3 p) { return {-p.x, p.y, p.z}; }
inline glm::vec3 image_from_body(glm::vec3 p) { return {-p.x, p.y, p.z}; }

/// What a structured-light depth sensor (Kinect v1) does to a clean rendered depth image, so that
/// a tracker trained on rendered depth meets what a sensor gives:
/// - depth comes from disparity in 1/8 pixel steps, so it is quantised in steps that grow with
///   the square of the distance (about 3 mm at 1 m, 4.5 cm at 4 m);
/// - noise of the same growth;
/// - pixels go missing along silhouette edges (the projector and the camera see the edge from
///   two places) and on surfaces seen at a grazing angle.
struct DepthArtifacts {
  float baseline_m = 0.075f;        ///< projector-camera baseline
  float focal_px = 580.0f;          ///< focal length the disparity is measured at (VGA)
  float noise_disparity = 0.35f;    ///< noise, in 1/8-pixel disparity steps (1 sigma)
  float edge_drop = 0.5f;           ///< probability a silhouette-edge pixel is lost
  float oblique_drop_slope = 4.0f;  ///< depth change per pixel, in pixel widths, above which pixels go missing
};
void depth_sensor_artifacts(DepthFrame& frame, std::uint64_t seed, const DepthArtifacts& artifacts = {});

/// Checks a frame's shape (sizes at least 16x12 and at most 4096x4096, mm the right length,
/// finite positive focal lengths); the error names `source`.
core::Status depth_frame_check(const DepthFrame& frame, std::string_view source);

}  // namespace engine::bodytrack
