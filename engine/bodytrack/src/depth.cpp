#include <engine/bodytrack/depth.hpp>

#include <cmath>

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
