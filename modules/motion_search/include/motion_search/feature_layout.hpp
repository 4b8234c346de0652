#pragma once
// The feature table of paper Table 1 (and our extension), walked by both the database build and
// the query build. Per frame, 25 numbers in a body-centred frame (height 1, heading removed about
// +y, x = the performer's right, z = forward):
//   position (15): hands relative to their shoulder, feet relative to their hip, head relative to neck;
//   distance (4): hand-hand, foot-foot, elbow-elbow, knee-knee;
//   tilt (6): angle from +y of torso->neck, neck->head, elbow->hand (x2), knee->foot (x2), radians.
// A window's features: layout `paper` = the time-weighted mean of each (eq. 1 / eq. 3, 25 numbers);
// layout `motion` (default) adds what the mean hides: each feature's standard deviation over the
// window, its change from the window's first half to its second (the motion's direction in time),
// and the robust speed of head, hands and feet relative to the torso (median-filtered against
// sensor jitter): 25 x 3 + 5 = 80 numbers.
//
// Confidence. Each feature uses some joints; its per-frame confidence is the minimum of theirs
// (a two-part feature such as hand-hand distance is only as trustworthy as its worse part, and the
// minimum does not punish it twice as a product would). Eq. 4: a feature's window confidence is the
// time-weighted mean of that per-frame confidence, missing joints counting 0, so it lies in [0, 1].
// Each feature also belongs to one or two of six body parts (head, torso, left/right arm,
// left/right leg) through which preset part confidences steer the forest's split sampling.

#include <engine/anim/body.hpp>
#include <engine/core/result.hpp>
#include <engine/core/span2d.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace motion_search {

using engine::anim::BodyFrame;
using engine::anim::BodyJoint;
using engine::anim::kBodyJoints;

enum class Part : std::uint8_t { head, torso, left_arm, right_arm, left_leg, right_leg };
inline constexpr std::size_t kParts = 6;
std::string_view part_name(Part p);
std::optional<Part> part_parse(std::string_view name);

/// Per-frame features: the paper's 25, then 12 of ours (elbow and knee directions: upper arm
/// relative to the shoulder, thigh relative to the hip), used by layout `limbs`.
inline constexpr std::size_t kPaperFrameFeatures = 25;
inline constexpr std::size_t kFrameFeatures = 37;

enum class FeatureKind : std::uint8_t { mean, stddev, trend, speed };
/// paper: the 25 window means of Table 1, lengths over body height. motion: + spread, trend and
/// speed (80). limbs (default): every length over the length of the limb it lies along (hand
/// over arm, foot over leg, head over the neck-head bone, elbow over upper arm, knee over thigh),
/// so a child, a tall adult and two rigs that put joints in different places give the same
/// numbers for the same movement; + elbow and knee directions; spread, trend and speed (116).
enum class Layout : std::uint8_t { paper = 0, motion = 1, limbs = 2 };
/// How a layout makes lengths comparable across people: over body height (the paper) or over
/// each limb's own length.
enum class Normalise : std::uint8_t { height, limbs };
inline constexpr std::uint8_t kLastLayout = 2;
std::string_view layout_name(Layout l);
std::optional<Layout> layout_parse(std::string_view s);
/// Every layout's name, in table order.
std::vector<std::string> layout_names();

/// What a per-frame feature measures between its two joints a and b: one body-frame axis of
/// a - b (offset), |a - b| (distance), or the angle of b - a from +y (tilt, radians).
enum class FrameMeasure : std::uint8_t { offset, distance, tilt };
/// The length a per-frame length is divided by under Normalise::limbs (under Normalise::height:
/// the body height). `arms`/`legs`: the sum of both; `arms_mean`: their mean.
enum class LimbLength : std::uint8_t {
  height, arm_left, arm_right, leg_left, leg_right, head, upper_arm_left, upper_arm_right, thigh_left, thigh_right, arms, legs, arms_mean
};

struct FeatureDef {
  std::string name;
  FeatureKind kind = FeatureKind::mean;
  int frame_feature = -1;               ///< which per-frame feature (mean/stddev/trend), or -1
  FrameMeasure measure = FrameMeasure::offset;  ///< per-frame features: what is measured between joints[0] and joints[1]
  int axis = -1;                        ///< offset: 0/1/2 for body-frame x/y/z
  LimbLength length = LimbLength::height;  ///< what a per-frame length is divided by (layouts over limbs)
  int speed_joint = -1;                 ///< BodyJoint for speed features
  int speed_axis = -1;                  ///< speed: -1 the speed, 0/1/2 its body-frame x/y/z part
  std::vector<BodyJoint> joints;        ///< joints the value depends on (confidence = their minimum)
  std::vector<Part> parts;              ///< one or two parts
};

/// A layout, as one row of the layout table (feature_layout.cpp, kLayouts): which per-frame
/// features it takes, how it normalises lengths, and which window statistics it adds. A new
/// layout is one new row (and its Layout value).
struct LayoutDesc {
  Layout id;
  std::string_view name;
  std::size_t frame_features;  ///< the first N of frame_feature_table(): kPaperFrameFeatures or kFrameFeatures
  Normalise normalise;
  bool spread_and_trend;       ///< + each feature's stddev and first-to-second-half change
  bool speeds;                 ///< + the robust speed of head, hands and feet
  bool speed_axes;             ///< + those speeds' body-frame x, y, z parts
};
const LayoutDesc& layout_desc(Layout layout);

/// The table for a layout; the same table builds database windows and queries.
const std::vector<FeatureDef>& feature_table(Layout layout);
/// Per-frame feature definitions (names, joints, parts): the 25 paper features, then ours.
const std::array<FeatureDef, kFrameFeatures>& frame_feature_table();

/// A joint the sensor reported: confidence above 0 and a finite position. (Inline: a query tests
/// every joint of every frame of its window.)
inline bool joint_present(const BodyFrame& f, BodyJoint j) {
  constexpr float big = std::numeric_limits<float>::max();
  const glm::vec3& p = f[j];
  return f.conf(j) > 0.0f && std::fabs(p.x) <= big && std::fabs(p.y) <= big && std::fabs(p.z) <= big;
}
/// A frame that holds a body: at least kBodyMinJoints joints present.
inline constexpr int kBodyMinJoints = 3;
inline bool frame_has_body(const BodyFrame& f) {
  int seen = 0;
  for (std::size_t j = 0; j < kBodyJoints; ++j) seen += joint_present(f, BodyJoint(j));
  return seen >= kBodyMinJoints;
}

/// acos on [-1, 1] as the tilt features compute it: Abramowitz & Stegun 4.4.46,
/// acos(x) = sqrt(1 - x) * p(x) for 0 <= x <= 1 with a degree-7 polynomial p (error under 2e-8 rad
/// before float rounding), acos(-x) = pi - acos(x). Inline and branch-free: libm's acosf was a
/// third of the per-frame features' time.
inline float tilt_acos(float x) {
  const float a = std::fabs(x);
  float p = -0.0012624911f;
  p = p * a + 0.0066700901f;
  p = p * a - 0.0170881256f;
  p = p * a + 0.0308918810f;
  p = p * a - 0.0501743046f;
  p = p * a + 0.0889789874f;
  p = p * a - 0.2145988016f;
  p = p * a + 1.5707963050f;
  const float r = std::sqrt(1.0f - a) * p;
  return x < 0.0f ? 3.14159265358979f - r : r;
}

/// How a layout makes lengths comparable across people (its row in the layout table).
Normalise layout_normalise(Layout layout);

/// A performer's size: body height and the limb lengths features are divided by (metres).
/// Each length is the median over frames where both of its joints are tracked (confidence >= 0.5;
/// frames with lower confidence when it is never tracked better), missing ones filled from the
/// other side or from the others by body proportions, so any body with one arm or one leg seen
/// gets a size.
struct BodyScale {
  double height = 0;
  std::array<double, 2> arm{}, leg{}, upper_arm{}, thigh{};  ///< [0] left, [1] right
  double head = 0;                                          ///< neck to head joint
  std::size_t frames_used = 0;                              ///< frames that held a tracked body
};
/// Error only when no frame holds a usable body (no limb and no trunk ever seen).
engine::core::Result<BodyScale> body_scale_estimate(std::span<const BodyFrame> frames);
/// The scale of the mirrored body (left and right swapped).
BodyScale body_scale_mirror(const BodyScale& s);

/// Per-frame values and per-frame confidences of one body stream, height-normalised.
struct FrameFeatures {
  engine::core::Array2D<float> values;       ///< frames x 25 (NaN where a joint is missing)
  engine::core::Array2D<float> confidence;   ///< frames x 25: min confidence of the feature's joints
  engine::core::Array2D<float> joint_conf;   ///< frames x 15
  std::vector<double> times;
  std::vector<float> weights;                ///< per-frame time-axis confidence (stream weight column)
  /// end-effector positions relative to the torso in the body frame (head, hands, feet), per frame
  engine::core::Array2D<glm::vec3> effectors;  ///< frames x 5
  Normalise normalise = Normalise::height;
};

/// Body height in metres estimated from the frames: head-neck + neck-torso + torso-hip centre +
/// mean leg (hip-knee-foot), each the median over frames where both joints are present. Works on
/// sensor streams and mocap alike, whatever the pose. When part of that chain is never tracked,
/// the height comes from the limbs that are (body_scale_estimate). Error when no body is usable.
engine::core::Result<double> stream_body_height(std::span<const BodyFrame> frames);

/// Per-frame features of a stream. `height_m` normalises lengths (use stream_body_height).
FrameFeatures frame_features(std::span<const BodyFrame> frames, double height_m);
/// Per-frame features with lengths normalised the layout's way.
FrameFeatures frame_features(std::span<const BodyFrame> frames, const BodyScale& scale, Normalise normalise);
/// The same into `out`, reusing its storage (a query path that must not allocate).
void frame_features_into(FrameFeatures& out, std::span<const BodyFrame> frames, const BodyScale& scale, Normalise normalise);

/// Time-axis confidence (eq. 3): intervals [begin_s, end_s] relative to the window start with a
/// weight; elsewhere the stream's own per-frame weight (1 by default).
struct TimeConfidence {
  double begin_s = 0, end_s = 0;
  float weight = 1;
};

struct WindowOptions {
  Layout layout = Layout::motion;
  std::vector<TimeConfidence> time_confidence;
  bool literal_eq3 = false;  ///< the paper's printed (unnormalised) form of eq. 3
};

/// Features of the window of frames [first, first + count) (eq. 1 / eq. 3) and each feature's
/// window confidence (eq. 4). Outputs sized feature_table(layout).size().
void window_features(std::span<float> out_values, std::span<float> out_confidence, const FrameFeatures& ff,
                     std::size_t first, std::size_t count, const WindowOptions& options);

/// Eq. 4 per joint over a window: mean confidence (missing = 0), in [0, 1].
std::array<float, kBodyJoints> window_joint_confidence(const FrameFeatures& ff, std::size_t first, std::size_t count);

/// The same stream seen in a mirror: left and right swapped, x negated.
std::vector<BodyFrame> mirror_frames(std::span<const BodyFrame> frames);

}  // namespace motion_search
