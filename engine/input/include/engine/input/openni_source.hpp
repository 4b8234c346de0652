#pragma once
// The OpenNI2 sensor path: enumerate devices, open a device (or an .oni recording), report
// connect/disconnect, stream depth. Skeletons come from NiTE2's user tracker, which no Debian
// package provides: the source looks for libNiTE2.so at run time and, where it is not installed,
// says so once and delivers depth only (no body frames). Bodies without NiTE2 come from the
// engine's depth tracker: OpenNiDepthSource hands the depth frames out as a DepthSource, and
// openni_body_source picks NiTE2 or the depth tracker (BodyTracking). OpenNI2 types stay in the .cpp.

#include <engine/input/body_source.hpp>
#include <engine/input/depth_source.hpp>

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace engine::input {

struct OpenNiDeviceInfo {
  std::string uri, name, vendor;
};

/// Devices OpenNI2 sees now (initialises OpenNI2 on first use).
core::Result<std::vector<OpenNiDeviceInfo>> openni_devices();

/// NiTE2 (libNiTE2.so) can be loaded and initialised (looked for once per process; the callers
/// say why not where it matters: openni_body_source, an OpenNiSource opened with NiTE asked for).
bool openni_nite_available();

struct OpenNiOptions {
  /// Start NiTE2's user tracker when libNiTE2.so is installed; off: depth only (NiTE2 is not loaded).
  bool nite = true;
  /// Keep up to this many depth frames read for take_depth() (0: none kept). A recording is read
  /// no further ahead than that; a live device drops the oldest.
  std::size_t keep_depth = 0;
};

class OpenNiSource final : public BodySource {
 public:
  /// uri: a device URI, an .oni file path, or empty for any device.
  static core::Result<std::unique_ptr<OpenNiSource>> open(const std::string& uri, const OpenNiOptions& options = {});
  ~OpenNiSource() override;

  core::Result<std::size_t> poll(double now_s, std::vector<anim::BodyFrame>& out) override;
  bool connected() const override;
  bool finished() const override;
  std::string describe() const override;

  std::uint64_t depth_frames() const;        ///< depth frames read so far
  int depth_width() const, depth_height() const;
  std::uint16_t last_centre_depth_mm() const;  ///< depth at the image centre of the last frame
  bool has_skeleton_tracker() const;         ///< NiTE2 found at run time
  bool is_recording() const;                 ///< an .oni file, not a device

  /// The depth frames kept since the last call (OpenNiOptions::keep_depth), oldest first, in mm
  /// with intrinsics from the stream's fields of view (DepthIntrinsics::from_fov); time_s is the
  /// frame's own timestamp (device or recording clock, seconds). Returns how many were appended.
  std::size_t take_depth(std::vector<bodytrack::DepthFrame>& out);

  struct Impl;

 private:
  explicit OpenNiSource(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// An OpenNI2 device or recording as a DepthSource (NiTE2 is not started). A recording plays at
/// the pace of its timestamps from the first poll (every frame, in order); a live device's frames
/// are stamped now_s less their age by the device's clock.
class OpenNiDepthSource final : public DepthSource {
 public:
  static core::Result<std::unique_ptr<OpenNiDepthSource>> open(const std::string& uri);
  core::Result<std::size_t> poll(double now_s, std::vector<bodytrack::DepthFrame>& out) override;
  bool connected() const override { return sensor_->connected(); }
  bool finished() const override { return sensor_->finished() && pending_.empty(); }
  std::string describe() const override { return sensor_->describe(); }
  const OpenNiSource& sensor() const { return *sensor_; }

 private:
  explicit OpenNiDepthSource(std::unique_ptr<OpenNiSource> sensor) : sensor_(std::move(sensor)) {}
  std::unique_ptr<OpenNiSource> sensor_;
  std::deque<bodytrack::DepthFrame> pending_;  // read, not yet due (a recording)
  std::vector<bodytrack::DepthFrame> taken_;
  std::vector<anim::BodyFrame> no_bodies_;
  bool paced_ = false;
  double clock_offset_s_ = 0.0;  // caller's clock minus the recording's
  double last_time_s_ = -1e300;
};

/// Makes the depth tracking function when the depth tracker is chosen (e.g. loads its model).
using DepthTrackerFactory = std::function<core::Result<DepthTrackFn>()>;

/// Bodies from an OpenNI2 device or .oni recording. nite: NiTE2's user tracker, an error when
/// libNiTE2.so is not installed or cannot track this device. depth: a TrackedBodySource over
/// OpenNiDepthSource with the function `make_tracker` returns (its error is returned). automatic:
/// NiTE2 when it tracks this device, else the depth tracker; when that cannot be made either, the
/// sensor with depth only (no bodies), said once.
core::Result<std::unique_ptr<BodySource>> openni_body_source(const std::string& uri, BodyTracking tracking,
                                                             const DepthTrackerFactory& make_tracker);

}  // namespace engine::input
