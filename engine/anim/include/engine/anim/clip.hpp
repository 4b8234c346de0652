#pragma once
// A clip: a skeleton and a fixed-rate sequence of local poses (frames x joints arrays).
// Duration is (frames - 1) / fps. Sampling between frames interpolates (slerp for rotations).

#include <engine/anim/pose.hpp>
#include <engine/anim/skeleton.hpp>
#include <engine/core/span2d.hpp>

#include <string>

namespace engine::anim {

struct Clip {
  std::string name;
  Skeleton skeleton;
  double fps = 30.0;
  core::Array2D<glm::vec3> local_positions;  ///< frames x joints
  core::Array2D<glm::quat> local_rotations;  ///< frames x joints

  std::size_t frames() const { return local_rotations.rows(); }
  double duration_s() const { return frames() > 1 ? double(frames() - 1) / fps : 0.0; }
  /// Pose of one frame; frame must be in [0, frames()).
  Pose pose(std::size_t frame) const;
  /// Allocates arrays for n frames of the current skeleton, filled with the rest pose.
  void resize(std::size_t n);
  /// Stores a pose into frame `frame`.
  void set_pose(std::size_t frame, const Pose& pose);
};

/// Checks sizes, fps > 0, finite values and unit quaternions; the error names the clip, frame and joint.
core::Status clip_validate(const Clip& clip);

/// The pose at time t_s (clamped to [0, duration]), interpolating the two nearest frames.
Pose clip_sample(const Clip& clip, double t_s);

/// The same motion at another frame rate (sampled with clip_sample); keeps the duration.
Clip clip_resample(const Clip& clip, double fps);

/// Global joint positions of every frame (frames x joints).
core::Array2D<glm::vec3> clip_global_positions(const Clip& clip);

/// A copy of frames [first, first + count).
Clip clip_slice(const Clip& clip, std::size_t first, std::size_t count);

}  // namespace engine::anim
