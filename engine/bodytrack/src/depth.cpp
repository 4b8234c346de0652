#include <engine/bodytrack/depth.hpp>

#include <algorithm>
#include <cmath>
#include <random>

namespace engine::bodytrack {

DepthIntrinsics DepthIntrinsics::kinect_v1(int width, int height) {
  // Kinect v1 / PS1080 depth camera: 58.5 x 45.6 degrees, f = 571.26 px at 640x480 (the values
  // OpenNI and libfreenect's registration use).
  DepthIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = 571.26f * float(width) / 640.0f;
  k.cx = (float(width) - 1.0f) * 0.5f;
  k.cy = (float(height) - 1.0f) * 0.5f;
  return k;
}

DepthIntrinsics DepthIntrinsics::from_fov(int width, int height, float horizontal_fov, float vertical_fov) {
  DepthIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = float(width) * 0.5f / std::tan(horizontal_fov * 0.5f);
  k.fy = float(height) * 0.5f / std::tan(vertical_fov * 0.5f);
  k.cx = (float(width) - 1.0f) * 0.5f;
  k.cy = (float(height) - 1.0f) * 0.5f;
  return k;
}

glm::vec3 depth_to_camera(const DepthIntrinsics& k, float u, float v, float depth_mm) {
  float z = depth_mm * 0.001f;
  return {(u - k.cx) * z / k.fx, -(v - k.cy) * z / k.fy, z};
}

glm::vec2 camera_to_depth(const DepthIntrinsics& k, glm::vec3 p) {
  return {k.cx + p.x * k.fx / p.z, k.cy - p.y * k.fy / p.z};
}

void depth_sensor_artifacts(DepthFrame& f, std::uint64_t seed, const DepthArtifacts& a) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> noise(0.0f, a.noise_disparity);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  const int w = f.width(), h = f.height();
  const std::vector<std::uint16_t> clean = f.mm;
  // disparity in 1/8 pixel units: d = 8 f b / z
  const float k = 8.0f * a.focal_px * a.baseline_m * 1000.0f;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
      const float z = clean[i];
      if (z == 0) continue;
      bool edge = false;
      float slope = 0.0f;
      const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
      for (int n = 0; n < 4; ++n) {
        if (nx[n] < 0 || ny[n] < 0 || nx[n] >= w || ny[n] >= h) { edge = true; continue; }
        const float zn = clean[std::size_t(ny[n]) * std::size_t(w) + std::size_t(nx[n])];
        if (zn == 0 || zn - z > 100.0f) edge = true;
        else slope = std::max(slope, std::abs(zn - z));
      }
      // the size of one pixel on the surface at this depth, in mm
      const float pixel_mm = z / f.intrinsics.fx;
      if ((edge && unit(rng) < a.edge_drop) || slope > a.oblique_drop_slope * pixel_mm * (1.0f + unit(rng))) {
        f.mm[i] = 0;
        continue;
      }
      float d = std::round(k / z + noise(rng));
      f.mm[i] = d > 0.0f ? std::uint16_t(std::clamp(k / d, 1.0f, 65535.0f)) : std::uint16_t(0);
    }
}

core::Status depth_frame_check(const DepthFrame& frame, std::string_view source) {
  const auto& k = frame.intrinsics;
  if (k.width < 16 || k.height < 12 || k.width > 4096 || k.height > 4096)
    return core::fail(core::ErrorCode::invalid_argument, "{}: depth frame size {}x{} is outside 16x12..4096x4096", source, k.width,
                      k.height);
  if (frame.mm.size() != std::size_t(k.width) * std::size_t(k.height))
    return core::fail(core::ErrorCode::invalid_argument, "{}: depth frame holds {} pixels, {}x{} needs {}", source, frame.mm.size(),
                      k.width, k.height, std::size_t(k.width) * std::size_t(k.height));
  if (!(std::isfinite(k.fx) && std::isfinite(k.fy) && k.fx > 1.0f && k.fy > 1.0f && std::isfinite(k.cx) && std::isfinite(k.cy)))
    return core::fail(core::ErrorCode::invalid_argument, "{}: depth intrinsics are not usable (fx {}, fy {}, cx {}, cy {})", source, k.fx,
                      k.fy, k.cx, k.cy);
  return {};
}

}  // namespace engine::bodytrack
