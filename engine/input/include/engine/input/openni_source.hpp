#pragma once
// The OpenNI2 sensor path: enumerate devices, open a device (or an .oni recording), report
// connect/disconnect, stream depth. Skeletons would come from NiTE2's user tracker, which no
// Debian package provides: the source looks for libNiTE2.so at run time and, where it is not
// installed, says so once and delivers depth only (no body frames). OpenNI2 types stay in the .cpp.

#include <engine/input/body_source.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace engine::input {

struct OpenNiDeviceInfo {
  std::string uri, name, vendor;
};

/// Devices OpenNI2 sees now (initialises OpenNI2 on first use).
core::Result<std::vector<OpenNiDeviceInfo>> openni_devices();

class OpenNiSource final : public BodySource {
 public:
  /// uri: a device URI, an .oni file path, or empty for any device.
  static core::Result<std::unique_ptr<OpenNiSource>> open(const std::string& uri);
  ~OpenNiSource() override;

  core::Result<std::size_t> poll(double now_s, std::vector<anim::BodyFrame>& out) override;
  bool connected() const override;
  bool finished() const override;
  std::string describe() const override;

  std::uint64_t depth_frames() const;        ///< depth frames read so far
  int depth_width() const, depth_height() const;
  std::uint16_t last_centre_depth_mm() const;  ///< depth at the image centre of the last frame
  bool has_skeleton_tracker() const;         ///< NiTE2 found at run time

  struct Impl;

 private:
  explicit OpenNiSource(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace engine::input
