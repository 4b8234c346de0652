#pragma once
// A Kinect for Xbox 360 through libfreenect (Debian libfreenect0.5), and fakenect recordings.
//
// Debian's OpenNI2 has drivers for PrimeSense devices only, so a Kinect v1 opens through
// libfreenect. The library is loaded at run time by its soname (libfreenect.so.0.5): without it,
// opening says so in one message and the engine keeps running; with
// LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/fakenect (what Debian's `fakenect` wrapper sets) the
// same code replays a recording from the folder $FAKENECT_PATH instead of a device.
//
// Depth is 640x480 at 30 Hz in millimetres along the optical axis, in the depth camera's own
// frame (FREENECT_DEPTH_MM: not registered to the colour camera, so the intrinsics are the depth
// camera's, DepthIntrinsics::kinect_v1(640, 480)). A library without a millimetre mode (fakenect
// 0.5.3 replays only FREENECT_DEPTH_11BIT) gives raw 11-bit disparity, converted here with
// libfreenect's own disparity-to-depth model (kinect_raw_to_mm) and the recording's calibration
// (device.json beside INDEX.txt, which fakenect-record 0.6 and fakenect_write write), else the
// reference calibration below.
//
// libfreenect's event loop (freenect_process_events_timeout) runs on a capture thread of the
// source's own: fakenect paces a replay by sleeping inside that call, and a live device's USB
// transfers must be serviced even while the game loop is busy. poll() only takes the frames the
// thread has converted.

#include <engine/input/depth_source.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

namespace engine::input {

/// The numbers of libfreenect's disparity-to-depth model (registration.c, the device's "zero
/// plane" parameters and shift offset). Each Kinect reports its own; these are the usual values,
/// used where a recording carries none.
struct KinectDepthCalibration {
  double dcmos_emitter_distance_cm = 7.5;  ///< IR camera to projector baseline
  double reference_distance_mm = 120.0;    ///< the zero plane (the model's R; its scale is 10 x R mm)
  double reference_pixel_size_mm = 0.1042; ///< IR sensor pixel size at the zero plane
  double const_shift = 200.0;              ///< raw disparity offset
};

inline constexpr std::uint16_t kKinectRawNoValue = 2047;  ///< FREENECT_DEPTH_RAW_NO_VALUE
inline constexpr std::uint16_t kKinectMaxMm = 10000;      ///< FREENECT_DEPTH_MM_MAX_VALUE

/// Raw 11-bit disparity -> millimetres for every raw value 0..2047, the table libfreenect builds
/// (freenect_raw_to_mm, truncated to whole mm). Entries with no depth (2047, disparities at or
/// past the model's infinity, depths of kKinectMaxMm or more) are 0.
std::array<std::uint16_t, 2048> kinect_raw_to_mm_table(const KinectDepthCalibration& calibration = {});

/// The raw disparity whose depth (in `table`) is nearest to `mm`; kKinectRawNoValue for 0 and for
/// depths outside what the table can express (nearer than raw 0, farther than its last valid
/// entry by more than half a step).
std::uint16_t kinect_mm_to_raw(const std::array<std::uint16_t, 2048>& table, std::uint16_t mm);

struct FreenectOptions {
  int device_index = 0;
  /// Depth frames held for poll() at most; the oldest is dropped (and counted) past it.
  std::size_t max_queued = 8;
  /// A live device that delivers no frame for this long is reported lost (0: never). Not used
  /// for a replay, which only pauses where the recording did.
  double stall_timeout_s = 5.0;
  /// The library to load: a soname (found like any library, LD_LIBRARY_PATH first) or a path.
  std::string library;  ///< empty: the soname the build found (libfreenect.so.0.5)
};

class FreenectSource final : public DepthSource {
 public:
  /// Opens Kinect #options.device_index and starts its depth stream. Errors (each one message):
  /// the library is missing; no Kinect is found (none on USB, or an index past the ones found);
  /// it cannot be opened; under fakenect, $FAKENECT_PATH is unset or not a usable recording, or
  /// a recording was already replayed in this process (fakenect reads one index per process).
  static core::Result<std::unique_ptr<FreenectSource>> open(const FreenectOptions& options = {});
  ~FreenectSource() override;

  /// Frames converted by the capture thread since the last poll, time-stamped on the caller's
  /// clock: now_s less how long ago (real time) each arrived, kept in order. Once the device is
  /// lost: the frames from before the loss appended and the error returned, in the same poll
  /// (and the error on every poll after).
  core::Result<std::size_t> poll(double now_s, std::vector<bodytrack::DepthFrame>& out) override;
  bool connected() const override;
  /// A replay whose index has ended and whose frames have all been polled (fakenect 0.5.3 stops at
  /// the end of its index; 0.6 and later replay it in a loop, so there a replay never finishes).
  bool finished() const override;
  std::string describe() const override;

  bool replay() const;                 ///< fakenect, not a device
  std::uint64_t frames_received() const;  ///< depth frames the library delivered
  std::uint64_t frames_dropped() const;   ///< of them, dropped because poll() fell behind

  struct Impl;

 private:
  explicit FreenectSource(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// The folder of the fakenect replay library that matches the libfreenect found at build time
/// (/usr/lib/x86_64-linux-gnu/fakenect), or empty when libfreenect0.5 did not ship it.
std::filesystem::path fakenect_library_dir();

/// Writes `frames` as a fakenect recording in `folder` (made if missing): one depth file per
/// frame, "d-<time>-<n>.pgm" holding a one-line PGM header ("P5 640 480 65535") and 640x480 raw
/// 11-bit disparities as host-order uint16 (what fakenect 0.5.3 copies into its callback
/// unchanged: not big-endian PGM samples), each converted from mm by kinect_mm_to_raw with
/// `calibration`; device.json with that calibration (fakenect 0.6's millimetre replay reads it);
/// INDEX.txt last. Every file is written atomically, so an interrupted write leaves no index that
/// names a missing or partial file. Frames must be 640x480 (the only mode fakenect replays) with
/// non-decreasing time_s; fakenect sleeps the time between consecutive frames' names.
core::Status fakenect_write(const std::filesystem::path& folder, std::span<const bodytrack::DepthFrame> frames,
                            const KinectDepthCalibration& calibration = {});

}  // namespace engine::input
