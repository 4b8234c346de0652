#pragma once
// A sensor model: how one real skeleton tracker (Kinect SDK, NiTE, ...) differs from mocap, fitted
// from the unlabelled statistics of its recordings and applied by kinect_simulate
// (KinectSimOptions::model).
//
// Placement, relative to where a mocap rig mapped by body_map_auto puts each joint, in terms that
// transfer across body sizes:
//  - shoulders and hips spread about their centre by a ratio of their width;
//  - hand moved along elbow->hand by a fraction of the forearm, foot along knee->foot by a fraction
//    of the shank, head along neck->head by a fraction of that distance (after the neck moved);
//  - neck and torso moved along the trunk axis (hip centre -> shoulder centre) by a fraction of
//    the trunk length.
// Jitter: per joint, an AR(1) process per axis with stationary std `jitter_m` and lag-1
// autocorrelation `jitter_lag1` at 30 Hz (at f Hz the coefficient is lag1^(30/f); the std stays).
// Confidence: per joint, two-state runs: "lost" (confidence 0, no position) with a share of frames
// and a mean run length in seconds, and "inferred" (position kept, confidence `inferred_confidence`,
// jitter times `inferred_jitter_scale`) likewise; for a sensor with continuous confidence (MSR
// Action3D) "inferred" is every frame under 0.75 and its confidence is the mean there, which may be
// ~0 with a position, as that sensor gives. Whole-body losses (no skeleton at all) have their own
// share and run length. The torso-occlusion test of the simulator adds inferred frames on top.
//
// File (`.sensor`, text, one `key value...` per line, `#` comments, blank lines ignored):
//   mosearch-sensor-model 1                 first line, the version
//   name utkinect                           [A-Za-z0-9_.-]+
//   fps 30                                  native frame rate, (0, 1000]
//   shoulder_width_ratio 1.1                (0.2, 5)
//   hip_width_ratio 1.3                     (0.2, 5)
//   hand_offset 0.2                         fraction of forearm, [-1, 2]
//   foot_offset 0.0                         fraction of shank, [-1, 2]
//   head_offset 0.1                         fraction of neck->head, [-1, 2]
//   neck_offset 0.0                         fraction of trunk, [-1, 1]
//   torso_offset 0.0                        fraction of trunk, [-1, 1]
//   body_loss 0.01 0.5                      share [0, 1), mean run s (> 0)
//   inferred_jitter_scale 1.5               [0.1, 20]
//   joint NAME jitter_m lag1 loss_share loss_mean_s inferred_share inferred_mean_s inferred_confidence
//                                           one line per NiTE joint (all 15, once each): jitter_m
//                                           [0, 1], lag1 [0, 0.999], shares [0, 1) (their sum < 1),
//                                           run lengths > 0, confidence [0, 1]
// Every key is required exactly once; anything else is an error naming file and line.

#include <engine/anim/body.hpp>
#include <engine/core/result.hpp>

#include <array>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

namespace engine::anim {

inline constexpr std::string_view kSensorModelMagic = "mosearch-sensor-model";
inline constexpr int kSensorModelVersion = 1;

struct SensorPlacement {
  double shoulder_width_ratio = 1.0;  ///< sensor shoulder width / mocap shoulder width
  double hip_width_ratio = 1.0;
  double hand_offset = 0.0;   ///< along elbow->hand, fraction of forearm length
  double foot_offset = 0.0;   ///< along knee->foot, fraction of shank length
  double head_offset = 0.0;   ///< along neck->head, fraction of the neck->head distance
  double neck_offset = 0.0;   ///< along hip centre->shoulder centre, fraction of trunk length
  double torso_offset = 0.0;  ///< likewise
};

struct SensorJointModel {
  double jitter_m = 0.0;      ///< stationary std per axis, metres
  double jitter_lag1 = 0.0;   ///< AR(1) lag-1 autocorrelation at 30 Hz
  double loss_share = 0.0;    ///< share of frames lost (confidence 0, no position)
  double loss_mean_s = 0.1;   ///< mean length of a loss run
  double inferred_share = 0.0;
  double inferred_mean_s = 0.1;
  double inferred_confidence = 0.5;
};

struct SensorModel {
  std::string name = "sensor";
  double fps = 30.0;  ///< native frame rate (simulation runs at KinectSimOptions::fps)
  SensorPlacement placement;
  std::array<SensorJointModel, kBodyJoints> joints{};
  double body_loss_share = 0.0;  ///< share of frames with no skeleton at all
  double body_loss_mean_s = 0.1;
  double inferred_jitter_scale = 1.0;

  /// AR(1) coefficient of joint `j` at `fps` frames per second.
  double jitter_coefficient(std::size_t j, double fps) const;
};

/// Text form (see the format above); numbers are printed with 6 significant digits.
std::string sensor_model_to_text(const SensorModel& model);
core::Result<SensorModel> sensor_model_parse(std::string_view text, const std::string& file_name);
core::Result<SensorModel> sensor_model_load(const std::filesystem::path& path);
core::Status sensor_model_save(const SensorModel& model, const std::filesystem::path& path);

/// Moves mocap-placed joints where the sensor puts them (placement only; no noise).
std::array<glm::vec3, kBodyJoints> sensor_place(const SensorPlacement& placement,
                                                const std::array<glm::vec3, kBodyJoints>& mocap);

struct SensorFitOptions {
  std::string name = "sensor";
  double tracked_threshold = 0.75;  ///< confidence at or above: tracked; below (with a position): inferred
  double max_gap_s = 2.0;         ///< longer time gaps split a stream instead of counting as body loss
  double still_speed_mps = 0.2;   ///< jitter only where the ~1 s mean speed is below this and the ~0.5 s one below 2.5x (0: everywhere)
};

/// Fits a sensor model from real sensor streams (unlabelled: only positions, confidence and
/// times are read) against mocap body streams (clip_to_body_stream of mocap clips, any rate).
/// A lost joint is one whose position is not finite; a frame-time gap of k periods adds k-1 frames
/// of whole-body loss. Placement (every finite position,
/// whatever its confidence): medians of the size-normalised lengths (body scale = mean of
/// upper-arm and thigh lengths, lengths corrected for the fitted jitter) and trunk-axis
/// fractions, sensor against mocap. Jitter: variances V1, V2 of second differences at lags 1 and 2
/// (x[t+k] - 2x[t] + x[t-k]) on still windows (~1 s mean speed under still_speed_mps) of regular
/// steps where the joint stays tracked; for AR(1) noise V2/V1 = (1+a)(3-a^2)/(3-a) gives the
/// coefficient a at the native rate and V1 = s^2 (6 - 8a + 2a^2) the std; lag-1 at 30 Hz is
/// a^(fps/30), at most 0.95. Low native rates (UTKinect's ~7.5 Hz) pin the 30 Hz lag-1 loosely.
core::Result<SensorModel> sensor_model_fit(std::span<const BodyStream> real_streams,
                                           std::span<const BodyStream> mocap_reference,
                                           const SensorFitOptions& options = {});

}  // namespace engine::anim
