#pragma once
// The input system's one interface for bodies: timestamped 15-joint frames with per-joint
// confidence, whatever produces them. Implementations: a recorded body stream (real time or
// stepped by the frame clock, looping or not), the Kinect simulator over a clip (live), and the
// OpenNI2 sensor (engine/input/openni_source.hpp). Tests and CI use the first two.

#include <engine/anim/body.hpp>
#include <engine/anim/body_map.hpp>
#include <engine/anim/kinect_sim.hpp>
#include <engine/core/result.hpp>

#include <memory>
#include <string>
#include <vector>

namespace engine::input {

class BodySource {
 public:
  virtual ~BodySource() = default;
  /// Appends the frames that have become available by `now_s` (seconds on the caller's clock since
  /// the source started). Their time_s is on that clock too. An error means the sensor is gone.
  virtual core::Result<std::size_t> poll(double now_s, std::vector<anim::BodyFrame>& out) = 0;
  virtual bool connected() const = 0;
  /// True once a non-looping source has delivered its last frame.
  virtual bool finished() const { return false; }
  virtual std::string describe() const = 0;
};

/// Plays a body stream: frame k is due at start_s + (frame k time - first frame time) on the
/// caller's clock (real time, or the stepped frame clock), looping or not.
class RecordedSource final : public BodySource {
 public:
  RecordedSource(anim::BodyStream stream, bool loop, std::string name = "recording", double start_s = 0.0);
  core::Result<std::size_t> poll(double now_s, std::vector<anim::BodyFrame>& out) override;
  bool connected() const override { return true; }
  bool finished() const override { return !loop_ && next_ >= stream_.frames.size(); }
  std::string describe() const override { return name_; }
  const anim::BodyStream& stream() const { return stream_; }

 private:
  anim::BodyStream stream_;
  bool loop_;
  std::string name_;
  std::size_t next_ = 0;
  double cycle_offset_ = 0.0;  // start_s, plus one period per completed loop
  double period_ = 0.0;
};

/// The Kinect simulator over a clip, delivered live (frames appear as the clock reaches them).
class SimulatedSource final : public BodySource {
 public:
  static core::Result<std::unique_ptr<SimulatedSource>> create(const anim::Clip& clip, const anim::KinectSimOptions& options,
                                                               bool loop);
  core::Result<std::size_t> poll(double now_s, std::vector<anim::BodyFrame>& out) override { return player_.poll(now_s, out); }
  bool connected() const override { return true; }
  bool finished() const override { return player_.finished(); }
  std::string describe() const override { return "simulated Kinect: " + player_.describe(); }

 private:
  explicit SimulatedSource(RecordedSource player) : player_(std::move(player)) {}
  RecordedSource player_;
};

}  // namespace engine::input
