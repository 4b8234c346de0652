#pragma once
// Depth sensors as one interface, and bodies from depth without NiTE.
//
// A DepthSource hands out depth frames (millimetres plus the sensor's intrinsics,
// bodytrack::DepthFrame) on the caller's clock, like BodySource::poll does for bodies.
// Implementations: FreenectSource (a Kinect for Xbox 360 through libfreenect, or a fakenect
// replay; freenect_source.hpp) and OpenNiDepthSource (an OpenNI2 device or .oni recording;
// openni_source.hpp).
//
// TrackedBodySource turns a DepthSource into a BodySource with a tracking function: each new depth
// frame gives at most one body frame. The function is a std::function so that engine::input does
// not depend on how the tracker works; the real caller passes a lambda over
// bodytrack::BodyTracker::track.

#include <engine/anim/body.hpp>
#include <engine/bodytrack/depth.hpp>
#include <engine/core/result.hpp>
#include <engine/input/body_source.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace engine::input {

class DepthSource {
 public:
  virtual ~DepthSource() = default;
  /// Appends the depth frames that have become available by `now_s` (seconds on the caller's
  /// clock since the source started), oldest first; their time_s is on that clock too, never
  /// after now_s and never before an earlier frame's. An error means the sensor is gone (the
  /// message names it); frames that arrived before it are delivered first.
  virtual core::Result<std::size_t> poll(double now_s, std::vector<bodytrack::DepthFrame>& out) = 0;
  virtual bool connected() const = 0;
  /// True once a recording has delivered its last frame.
  virtual bool finished() const { return false; }
  virtual std::string describe() const = 0;
};

/// Plays recorded depth frames (e.g. depth the renderer drew): frame k is due at
/// start_s + (frame k time - first frame time) on the caller's clock, real time or stepped, like
/// RecordedSource does for bodies. Not looping; finished once the last frame is delivered.
class RecordedDepthSource final : public DepthSource {
 public:
  /// frames' time_s must not decrease.
  RecordedDepthSource(std::vector<bodytrack::DepthFrame> frames, std::string name = "recorded depth", double start_s = 0.0);
  core::Result<std::size_t> poll(double now_s, std::vector<bodytrack::DepthFrame>& out) override;
  bool connected() const override { return true; }
  bool finished() const override { return next_ >= frames_.size(); }
  std::string describe() const override { return name_; }

 private:
  std::vector<bodytrack::DepthFrame> frames_;
  std::string name_;
  double start_s_;
  std::size_t next_ = 0;
};

/// One depth frame in, the performer's body out (nullopt: nobody in front of the sensor), time_s
/// from the frame. An error is a frame the tracker cannot read.
using DepthTrackFn = std::function<core::Result<std::optional<anim::BodyFrame>>(const bodytrack::DepthFrame&)>;

/// Bodies from a depth sensor through a tracking function.
class TrackedBodySource final : public BodySource {
 public:
  /// `depth` and `track` must be set; `name` is what describe() says of the tracker.
  TrackedBodySource(std::unique_ptr<DepthSource> depth, DepthTrackFn track, std::string name = "depth body tracker");

  /// Polls the depth source and tracks every new frame, in order: each gives at most one body
  /// (time_s the depth frame's). A depth source's error or a tracking error ends the poll with
  /// that error (the frames tracked before it are appended).
  core::Result<std::size_t> poll(double now_s, std::vector<anim::BodyFrame>& out) override;
  bool connected() const override { return depth_->connected(); }
  bool finished() const override { return depth_->finished(); }
  std::string describe() const override;

  /// The last depth frame tracked (for a panel view); null before the first.
  const bodytrack::DepthFrame* last_depth() const { return has_last_ ? &last_ : nullptr; }
  /// The body tracked from last_depth(), if there was one.
  const std::optional<anim::BodyFrame>& last_body() const { return last_body_; }
  std::uint64_t depth_frames() const { return depth_frames_; }  ///< depth frames tracked so far
  std::uint64_t bodies() const { return bodies_; }              ///< of them, frames that gave a body
  const DepthSource& depth() const { return *depth_; }

 private:
  std::unique_ptr<DepthSource> depth_;
  DepthTrackFn track_;
  std::string name_;
  std::vector<bodytrack::DepthFrame> pending_;  // reused between polls
  bodytrack::DepthFrame last_;
  bool has_last_ = false;
  std::optional<anim::BodyFrame> last_body_;
  std::uint64_t depth_frames_ = 0, bodies_ = 0;
};

/// Where bodies come from on a depth sensor that might have NiTE2: its user tracker, our depth
/// tracker, or NiTE2 when it is installed and the depth tracker otherwise.
enum class BodyTracking { nite, depth, automatic };

/// "nite", "depth", "auto" (as on the command line); nullopt for anything else.
std::optional<BodyTracking> body_tracking_parse(std::string_view name);

}  // namespace engine::input
