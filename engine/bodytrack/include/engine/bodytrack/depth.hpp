#pragma once
// A depth frame as every depth sensor gives it: millimetres along the optical axis per pixel (0 =
// no reading), with the sensor's pinhole intrinsics. Camera space is NiTE's: metres, x to the
// image's right, y up, z away from the sensor, so a performer facing the sensor has their left
// hand at +x. The body tracker (tracker.hpp) reads these; the OpenNI2 and libfreenect sources
// (engine/input) and the renderer's depth pass (engine/render) make them.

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

/// The camera-space point (metres) of pixel (u, v) at depth_mm.
glm::vec3 depth_to_camera(const DepthIntrinsics& k, float u, float v, float depth_mm);
/// The pixel a camera-space point (metres, z > 0) projects to.
glm::vec2 camera_to_depth(const DepthIntrinsics& k, glm::vec3 p);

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
