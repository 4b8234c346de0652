#pragma once
// A Kinect v1 + NiTE simulator: turns a clip into the body stream a sensor would have given.
// 30 Hz; a sensor placed in front of the performer (distance, height, yaw); per-joint noise that
// is temporally correlated (about 2 cm, worse at hands and feet); NiTE-style confidence (1 tracked,
// 0.5 inferred, 0 lost) from a self-occlusion test against the torso as seen from the sensor and
// from the field of view; random dropouts. Seeded: the same inputs and seed give the same stream.
// With a SensorModel (options.model) the hand-set placement, noise and dropout constants give way
// to that model's placement offsets, per-joint AR(1) jitter (rescaled to options.fps), per-joint
// loss and inferred runs and whole-body losses; the sensor geometry, field of view and torso
// occlusion test stay. Without one the output is exactly the hand-set simulator's.

#include <engine/anim/body.hpp>
#include <engine/anim/body_map.hpp>
#include <engine/anim/clip.hpp>
#include <engine/anim/sensor_model.hpp>

#include <cstdint>

namespace engine::anim {

struct KinectSimOptions {
  std::uint64_t seed = 1;
  double fps = 30.0;
  double distance_m = 3.0;          ///< sensor to the performer's start position (a raised hand stays in view)
  double sensor_height_m = 0.9;
  double yaw_deg = 0.0;             ///< performer's facing relative to looking straight at the sensor
  /// The sensor's tilt about its own x axis, degrees: positive looks down (a sensor on a shelf),
  /// negative up (one on the floor). Its height stays sensor_height_m: raise it with the tilt to
  /// keep the performer in view (about distance * tan(pitch) above the torso).
  double pitch_deg = 0.0;
  double noise_m = 0.02;            ///< std of positional noise at trunk joints
  double extremity_noise_scale = 1.8;  ///< hands and feet are noisier
  double inferred_noise_scale = 2.5;   ///< inferred (occluded) joints are noisier still
  double dropout_rate_hz = 0.15;    ///< per joint, rate at which a dropout starts
  double dropout_mean_s = 0.25;     ///< mean dropout length
  /// A person in front of a Kinect cannot travel metres: remove the performer's travel (the
  /// 1-second moving average of the torso's floor position), keeping sway and bounce.
  bool in_place = true;
  double fov_h_deg = 57.0, fov_v_deg = 43.0, min_range_m = 0.8, max_range_m = 4.0;
  /// A fitted sensor (assets/sensors/*.sensor); replaces noise_m, extremity_noise_scale,
  /// inferred_noise_scale, dropout_rate_hz and dropout_mean_s. Not owned; must outlive the call.
  /// The stream is still produced at `fps` (a 15 Hz model's jitter and runs are rescaled to it).
  const SensorModel* model = nullptr;
};

BodyStream kinect_simulate(const Clip& clip, const BodyMapping& mapping, const KinectSimOptions& options);

}  // namespace engine::anim
