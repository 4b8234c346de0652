#pragma once
// Body tracking from depth alone (no NiTE): Shotton et al., "Real-Time Human Pose Recognition in
// Parts from Single Depth Images" (CVPR 2011). The nearest person in front of the sensor is cut
// from the background and the floor; a randomised decision forest classifies each of their pixels
// into body parts by depth-difference features; per part, mean shift over the pixels' 3-D points
// (weighted by part probability and pixel area) finds the joint, pushed into the body by a
// learned depth offset. The 15 parts are the regions of the 15 NiTE joints (parts.hpp).
//
// Confidence per joint: the part's probability mass relative to what a fully visible part of
// that size holds, and agreement with the previous frame; a part the body hides gets low
// confidence, never a guess at 1. Smoothing is a One Euro filter per joint (little lag on fast
// moves such as a kick, strong smoothing at rest).

#include <engine/anim/body.hpp>
#include <engine/bodytrack/depth.hpp>
#include <engine/bodytrack/forest.hpp>

#include <filesystem>
#include <memory>
#include <optional>

namespace engine::bodytrack {

struct TrackerOptions {
  float min_depth_m = 0.5f, max_depth_m = 4.5f;  ///< the working range of the sensor
  int pixel_step = 2;           ///< classify every n-th pixel in x and y (1: every pixel)
  float bandwidth_m = 0.065f;   ///< mean shift kernel width
  bool smooth = true;           ///< One Euro filter over time
  float smooth_min_cutoff_hz = 1.5f, smooth_beta = 4.0f;
};

/// What the tracker saw in the last frame (for a panel view): per pixel, -1 not the person, else
/// the most likely part (0..14, BodyJoint order).
struct TrackerView {
  int width = 0, height = 0;
  std::vector<std::int8_t> parts;
};

class BodyTracker {
 public:
  explicit BodyTracker(PartForest forest, TrackerOptions options = {});
  /// Loads the forest file (forest.hpp); the error names the file.
  static core::Result<BodyTracker> load(const std::filesystem::path& model, TrackerOptions options = {});
  /// The shipped model, assets/bodytrack/body_parts.forest under core::assets_dir().
  static std::filesystem::path default_model_path();

  /// One depth frame in; the nearest person's 15 joints out (camera space, metres), time_s from
  /// the frame. nullopt when no person is in front of the sensor; an error for a malformed frame.
  core::Result<std::optional<anim::BodyFrame>> track(const DepthFrame& frame);
  /// Forget the previous frames (a new performer, a gap in the stream).
  void reset();

  const TrackerView& view() const { return view_; }
  const PartForest& forest() const { return forest_; }

 private:
  PartForest forest_;
  TrackerOptions options_;
  TrackerView view_;
  struct Filter;
  std::shared_ptr<Filter> filter_;
};

}  // namespace engine::bodytrack
