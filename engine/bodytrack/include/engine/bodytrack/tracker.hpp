#pragma once
// Body tracking from depth alone (no NiTE): Shotton et al., "Real-Time Human Pose Recognition in
// Parts from Single Depth Images" (CVPR 2011). The nearest person in front of the sensor is cut
// from the background and the floor; a randomised decision forest classifies each of their pixels
// into body parts by depth-difference features; per part, mean shift over the pixels' 3-D points
// (weighted by part probability and pixel area) finds the joint, pushed into the body by a
// learned depth offset. The 15 parts are the regions of the 15 NiTE joints (parts.hpp).
//
// Confidence per joint: the part's probability mass relative to what a well-found part holds
// (half of that or more: 1), times how convinced its pixels are (mean probability 0.5 or more:
// 1), and agreement with the previous frame; a part the body hides gets low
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
  int pixel_step = 1;           ///< classify every n-th pixel in x and y (1: every pixel)
  float bandwidth_m = 0.065f;   ///< mean shift kernel width
  bool smooth = true;           ///< One Euro filter over time
  float smooth_min_cutoff_hz = 1.5f, smooth_beta = 4.0f;
  /// A region whose joints average less confidence than this is not taken for a person (a
  /// chair or a sofa of a person's size gets parts too, but weak and scattered ones).
  float min_body_confidence = 0.35f;
  /// Each part's mode chosen with the others: the likeliest skeleton over every part's modes
  /// (bone lengths against body proportions), not each part's densest on its own.
  bool kinematic = true;
  /// A part's confidence against the typical mass of a well-found part scaled to this body's
  /// size (its total part mass against the typical total, 0.3 to 1), not the training bodies'
  /// typical size: a child's parts hold less area in m^2.
  bool size_relative_confidence = true;
  /// User detection, as NiTE's: a region is taken for a person only once part of it moves (1.5%
  /// of its pixels, 20 or more, where the frame about 0.3 s before saw nothing as near within a
  /// pixel: tracker.cpp, has_moved), and from then on followed while seen and up to 2 s after a
  /// frame without a body (a person standing still). A still object of a person's size, a chair or a coat stand, is never taken for one.
  /// For streams of frames (sensors, recordings: scene::depth_tracker_factory turns it on); off,
  /// every frame is judged alone (training and test shots, which have no frames before them).
  bool detect_by_motion = false;
  /// Joints from the leaves' offset votes (Girshick et al., "Efficient regression of
  /// general-activity human poses from depth images", ICCV 2011) where the forest holds them
  /// (tracker_calibrate_votes): every pixel votes for where the joints near it lie, so a hip
  /// inside the body is found from the trunk around it; off (or a forest without votes), from
  /// the mean shift of each part's own pixels. Either way the likeliest skeleton is chosen over
  /// the modes (choose_part_modes), and confidence comes from the part's pixels.
  bool offset_votes = true;
};

/// What the tracker saw in the last frame (for a panel view): per pixel, -1 not the person, else
/// the most likely part (0..14, BodyJoint order).
struct TrackerView {
  int width = 0, height = 0;
  std::vector<std::int8_t> parts;
};

/// The nearest person in front of the sensor: pixels in the working range, the floor plane (found
/// by RANSAC among the lower image's points, its normal within 35 degrees of camera up) removed,
/// connected by depth continuity, the nearest region of a person's size (at least 0.6 m tall and
/// 0.06 m^2), plus every region that reaches within 30 cm of it, in front or up to 40 cm behind (a
/// hand held towards the sensor, legs behind a leaning torso or cut off by lost pixels), as long
/// as the whole stays a person's size. When no region alone is a person's size, the nearest region
/// of 0.35 m and 0.03 m^2 or more whose whole, with what joins it, is (a child cut in two by a
/// depth jump at the waist).
/// A frame of the person alone (0 elsewhere), or nullopt when no region is a person's size.
/// `last_seen` (image space, metres), where the tracker had the person in the previous frame:
/// a region around it counts as the person down to 0.35 m tall and 0.03 m^2 (a crouching child).
std::optional<DepthFrame> person_segment(const DepthFrame& frame, const TrackerOptions& options = {},
                                         const glm::vec3* last_seen = nullptr);

/// Joint proposals of one person-only frame without smoothing or calibration applied: per part,
/// the mean-shift mode of its pixels' points (image space, metres, not pushed back) and its mass.
struct PartProposals {
  std::array<glm::vec3, kParts> mode{};
  std::array<float, kParts> mass{};
  /// the mean part probability of the pixels near the mode (a part seen is labelled with
  /// conviction; one the body hides leaks onto its neighbours with little)
  std::array<float, kParts> strength{};
};
PartProposals part_proposals(const PartForest& forest, const DepthFrame& person, const TrackerOptions& options,
                             TrackerView* view = nullptr);

/// One mean-shift mode of a part: where it is (image space, metres) and its density (the
/// kernel-weighted part probability there).
struct PartMode {
  glm::vec3 p;
  float density;
};
/// Which mode of each part (each part's modes densest first) makes the likeliest skeleton: a mode
/// costs -log of its density against its part's densest, and a bone (joint = mode + offset)
/// nothing within 35% of its expected length and log(1 + e^2) beyond, e in units of 35% past
/// that, so a hand mode on the other arm (the forest mixes left and right) loses to a weaker one
/// at the end of its own forearm, and bodies of other proportions are not pulled. Expected lengths
/// are body proportions in units of the torso-neck distance of the densest modes. Exact over the
/// skeleton tree (rooted at the torso) by dynamic programming; a part with no mode is skipped and
/// its children choose freely. Without both a torso and a neck mode, or with a torso-neck distance
/// outside 8-60 cm, every part keeps its densest mode (index 0).
std::array<int, kParts> choose_part_modes(const std::array<std::vector<PartMode>, kParts>& modes,
                                          const std::array<glm::vec3, kParts>& offset);

/// Fits the forest's joint_offset_m (per axis, the median from the surface mode to the true
/// joint, over modes within 25 cm of it) and full_mass (the median mass of modes within 12 cm)
/// on rendered frames
/// of people alone with their true joints (camera space).
core::Status tracker_calibrate(PartForest& forest, std::span<const PartImage> images,
                               std::span<const std::array<glm::vec3, kParts>> joints, const TrackerOptions& options = {});
/// Fills each leaf's joint votes from shots and their true joints (engine body space): per leaf
/// and joint, the mean offset from the pixels that reach the leaf to the joint, over the pixels
/// near it that agree, weighted by the share that agree (tracker.cpp says which pixels count).
core::Status tracker_calibrate_votes(PartForest& forest, std::span<const PartImage> images,
                                     std::span<const std::array<glm::vec3, kParts>> joints);

class BodyTracker {
 public:
  explicit BodyTracker(PartForest forest, TrackerOptions options = {});
  /// Loads the forest file (forest.hpp); the error names the file.
  static core::Result<BodyTracker> load(const std::filesystem::path& model, TrackerOptions options = {});
  /// The shipped model, assets/bodytrack/body_parts.forest under core::assets_dir().
  static std::filesystem::path default_model_path();

  /// One depth frame in; the nearest person's 15 joints out (body space, metres), time_s from
  /// the frame. Frames 640 pixels wide or more are first halved (every second pixel of every
  /// second row; the features are metric, so the forest reads any resolution the same way). nullopt when no person is in front of the sensor; an error for a malformed frame.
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
