#include <engine/anim/clip.hpp>

#include <algorithm>
#include <cmath>

namespace engine::anim {

Pose Clip::pose(std::size_t frame) const {
  ENGINE_ASSERT(frame < frames(), "Clip::pose: frame out of range");
  Pose p;
  auto pos = local_positions.row(frame);
  auto rot = local_rotations.row(frame);
  p.local_positions.assign(pos.begin(), pos.end());
  p.local_rotations.assign(rot.begin(), rot.end());
  return p;
}

void Clip::resize(std::size_t n) {
  const std::size_t j = skeleton.size();
  local_positions.resize(n, j);
  local_rotations.resize(n, j);
  Pose rest = Pose::rest(skeleton);
  for (std::size_t f = 0; f < n; ++f) set_pose(f, rest);
}

void Clip::set_pose(std::size_t frame, const Pose& pose) {
  ENGINE_ASSERT(pose.size() == skeleton.size(), "Clip::set_pose: pose does not match skeleton");
  std::copy(pose.local_positions.begin(), pose.local_positions.end(), local_positions.row(frame).begin());
  std::copy(pose.local_rotations.begin(), pose.local_rotations.end(), local_rotations.row(frame).begin());
}

core::Status clip_validate(const Clip& clip) {
  const std::size_t j = clip.skeleton.size();
  if (j == 0) return core::fail(core::ErrorCode::invalid_argument, "{}: clip has no skeleton", clip.name);
  if (!(clip.fps > 0.0) || !std::isfinite(clip.fps))
    return core::fail(core::ErrorCode::invalid_argument, "{}: frame rate {} is not positive", clip.name, clip.fps);
  if (clip.local_positions.cols() != j || clip.local_rotations.cols() != j ||
      clip.local_positions.rows() != clip.local_rotations.rows())
    return core::fail(core::ErrorCode::invalid_argument, "{}: pose arrays do not match the skeleton", clip.name);
  for (std::size_t f = 0; f < clip.frames(); ++f) {
    for (std::size_t i = 0; i < j; ++i) {
      const glm::vec3 p = clip.local_positions(f, i);
      const glm::quat q = clip.local_rotations(f, i);
      bool finite = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(q.w) &&
                    std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
      if (!finite)
        return core::fail(core::ErrorCode::invalid_argument, "{}: frame {} joint '{}' has a non-finite value", clip.name,
                          f, clip.skeleton.name(i));
      if (std::abs(glm::length(q) - 1.0f) > 1e-3f)
        return core::fail(core::ErrorCode::invalid_argument, "{}: frame {} joint '{}' rotation is not a unit quaternion",
                          clip.name, f, clip.skeleton.name(i));
    }
  }
  return {};
}

Pose clip_sample(const Clip& clip, double t_s) {
  ENGINE_ASSERT(clip.frames() > 0, "clip_sample on an empty clip");
  double x = std::clamp(t_s * clip.fps, 0.0, double(clip.frames() - 1));
  auto f0 = std::size_t(std::floor(x));
  std::size_t f1 = std::min(f0 + 1, clip.frames() - 1);
  float a = float(x - double(f0));
  if (a <= 0.0f || f0 == f1) return clip.pose(f0);
  return pose_lerp(clip.pose(f0), clip.pose(f1), a);
}

Clip clip_resample(const Clip& clip, double fps) {
  ENGINE_ASSERT(fps > 0.0, "clip_resample: fps must be positive");
  Clip out;
  out.name = clip.name;
  out.skeleton = clip.skeleton;
  out.fps = fps;
  std::size_t n = clip.frames() == 0 ? 0 : std::size_t(std::floor(clip.duration_s() * fps + 1e-6)) + 1;
  out.resize(n);
  for (std::size_t f = 0; f < n; ++f) out.set_pose(f, clip_sample(clip, double(f) / fps));
  return out;
}

core::Array2D<glm::vec3> clip_global_positions(const Clip& clip) {
  const std::size_t j = clip.skeleton.size();
  core::Array2D<glm::vec3> out(clip.frames(), j);
  std::vector<glm::quat> rot(j);
  Pose p;
  for (std::size_t f = 0; f < clip.frames(); ++f) {
    auto lp = clip.local_positions.row(f);
    auto lr = clip.local_rotations.row(f);
    p.local_positions.assign(lp.begin(), lp.end());
    p.local_rotations.assign(lr.begin(), lr.end());
    forward_kinematics(out.row(f), rot, clip.skeleton, p);
  }
  return out;
}

Clip clip_slice(const Clip& clip, std::size_t first, std::size_t count) {
  ENGINE_ASSERT(first + count <= clip.frames(), "clip_slice out of range");
  Clip out;
  out.name = clip.name;
  out.skeleton = clip.skeleton;
  out.fps = clip.fps;
  out.resize(count);
  for (std::size_t f = 0; f < count; ++f) out.set_pose(f, clip.pose(first + f));
  return out;
}

}  // namespace engine::anim
