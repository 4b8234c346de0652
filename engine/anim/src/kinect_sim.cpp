#include <engine/anim/kinect_sim.hpp>

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace engine::anim {
namespace {

using J = BodyJoint;

bool is_extremity(J j) {
  return j == J::left_hand || j == J::right_hand || j == J::left_foot || j == J::right_foot;
}
bool is_trunk(J j) {
  return j == J::torso || j == J::neck || j == J::left_shoulder || j == J::right_shoulder || j == J::left_hip ||
         j == J::right_hip;
}

// Closest points between segments p0-p1 and q0-q1: returns (s, t) parameters in [0, 1].
std::pair<float, float> closest_params(glm::vec3 p0, glm::vec3 p1, glm::vec3 q0, glm::vec3 q1) {
  glm::vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  float a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
  float c = glm::dot(d1, r), b = glm::dot(d1, d2);
  float denom = a * e - b * b;
  float s = denom > 1e-9f ? std::clamp((b * f - c * e) / denom, 0.0f, 1.0f) : 0.0f;
  float t = e > 1e-9f ? (b * s + f) / e : 0.0f;
  if (t < 0.0f) t = 0.0f, s = a > 1e-9f ? std::clamp(-c / a, 0.0f, 1.0f) : 0.0f;
  else if (t > 1.0f) t = 1.0f, s = a > 1e-9f ? std::clamp((b - c) / a, 0.0f, 1.0f) : 0.0f;
  return {s, t};
}

// The torso as the sensor sees it: a capsule from the hip centre to the shoulder centre whose
// radius is 40% of the shoulder width. A limb joint is occluded when the line of sight from the
// sensor (at the origin) to it passes through the capsule in front of the joint.
bool occluded_by_torso(const std::array<glm::vec3, kBodyJoints>& p, J joint) {
  if (is_trunk(joint)) return false;
  glm::vec3 ls = p[std::size_t(J::left_shoulder)], rs = p[std::size_t(J::right_shoulder)];
  glm::vec3 lh = p[std::size_t(J::left_hip)], rh = p[std::size_t(J::right_hip)];
  glm::vec3 top = 0.5f * (ls + rs), bottom = 0.5f * (lh + rh);
  float radius = 0.4f * glm::length(ls - rs);
  const glm::vec3& q = p[std::size_t(joint)];
  auto [s, t] = closest_params(glm::vec3(0.0f), q, bottom, top);
  glm::vec3 on_ray = s * q, on_axis = bottom + t * (top - bottom);
  if (glm::length(on_ray - on_axis) >= radius) return false;
  // the joint itself inside the capsule (hand on the belly) is still seen
  float joint_depth = glm::length(q), hit_depth = glm::length(on_ray);
  return hit_depth < joint_depth - 0.5f * radius;
}

// Two-state run process with stationary share p and mean run length L frames.
struct RunChain {
  double enter = 0.0, exit = 1.0, share = 0.0;
  bool on = false;
  RunChain() = default;
  RunChain(double p, double mean_frames) : share(p) {
    exit = std::clamp(1.0 / std::max(1.0, mean_frames), 0.0, 1.0);
    enter = p >= 1.0 ? 1.0 : std::clamp(exit * p / (1.0 - p), 0.0, 1.0);
  }
  void start(std::mt19937_64& rng) { on = share > 0.0 && std::uniform_real_distribution<double>(0.0, 1.0)(rng) < share; }
  bool step(std::mt19937_64& rng) {
    double u = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    on = on ? u >= exit : u < enter;
    return on;
  }
};

void simulate_with_model(BodyStream& stream, const std::vector<std::array<glm::vec3, kBodyJoints>>& bodies,
                         const SensorModel& m, const KinectSimOptions& o, const glm::mat3& world_to_sensor,
                         glm::vec3 sensor, std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double tan_h = std::tan(glm::radians(o.fov_h_deg / 2)), tan_v = std::tan(glm::radians(o.fov_v_deg / 2));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  RunChain body(m.body_loss_share, m.body_loss_mean_s * o.fps);
  std::array<RunChain, kBodyJoints> loss, inferred;
  std::array<double, kBodyJoints> coeff{};
  std::array<glm::dvec3, kBodyJoints> noise{};
  body.start(rng);
  for (std::size_t b = 0; b < kBodyJoints; ++b) {
    const auto& q = m.joints[b];
    loss[b] = RunChain(q.loss_share, q.loss_mean_s * o.fps);
    inferred[b] = RunChain(q.inferred_share, q.inferred_mean_s * o.fps);
    loss[b].start(rng);
    inferred[b].start(rng);
    coeff[b] = m.jitter_coefficient(b, o.fps);
    for (int k = 0; k < 3; ++k) noise[b][k] = q.jitter_m * gauss(rng);  // start stationary
  }
  for (std::size_t f = 0; f < bodies.size(); ++f) {
    auto world = sensor_place(m.placement, bodies[f]);
    std::array<glm::vec3, kBodyJoints> cam{};
    for (std::size_t b = 0; b < kBodyJoints; ++b) cam[b] = world_to_sensor * (world[b] - sensor);
    BodyFrame frame;
    frame.time_s = double(f) / o.fps;
    bool body_lost = f > 0 ? body.step(rng) : body.on;
    for (std::size_t b = 0; b < kBodyJoints; ++b) {
      const auto& q = m.joints[b];
      bool lost = f > 0 ? loss[b].step(rng) : loss[b].on;
      bool inf = f > 0 ? inferred[b].step(rng) : inferred[b].on;
      const glm::vec3& p = cam[b];
      bool in_view = p.z > o.min_range_m && p.z < o.max_range_m && std::abs(p.x / p.z) < tan_h &&
                     std::abs(p.y / p.z) < tan_v;
      inf = inf || occluded_by_torso(cam, J(b));
      double a = coeff[b], innovation = std::sqrt(1.0 - a * a);
      double sigma = q.jitter_m * (inf ? m.inferred_jitter_scale : 1.0);
      for (int k = 0; k < 3; ++k) noise[b][k] = a * noise[b][k] + innovation * sigma * gauss(rng);
      if (body_lost || lost || !in_view) {
        frame.confidence[b] = 0.0f;
        frame.positions[b] = glm::vec3(float(nan));
      } else {
        frame.confidence[b] = inf ? float(q.inferred_confidence) : 1.0f;
        frame.positions[b] = p + glm::vec3(noise[b]);
      }
    }
    stream.frames.push_back(frame);
  }
}

}  // namespace

BodyStream kinect_simulate(const Clip& clip, const BodyMapping& mapping, const KinectSimOptions& o) {
  BodyStream stream;
  stream.set_meta("source", "simulator");
  stream.set_meta("fps", fmt::format("{:g}", o.fps));
  stream.set_meta("clip", clip.name);
  stream.set_meta("seed", std::to_string(o.seed));
  if (clip.frames() == 0) return stream;

  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  const std::size_t n = clip.skeleton.size();
  std::vector<glm::vec3> gp(n);
  std::vector<glm::quat> gr(n);
  auto body_at = [&](double t) {
    forward_kinematics(gp, gr, clip.skeleton, clip_sample(clip, t));
    return body_positions(mapping, gp, gr);
  };

  // Sensor placement from the performer's first frame: in front of them, looking at them.
  auto first = body_at(0.0);
  glm::vec3 up(0, 1, 0);
  glm::vec3 right = (first[std::size_t(J::right_hip)] - first[std::size_t(J::left_hip)]) +
                    (first[std::size_t(J::right_shoulder)] - first[std::size_t(J::left_shoulder)]);
  right.y = 0.0f;
  if (glm::length(right) < 1e-6f) right = glm::vec3(1, 0, 0);
  right = glm::normalize(right);
  glm::vec3 forward = glm::cross(up, right);  // the performer's facing
  glm::vec3 start = first[std::size_t(J::torso)];
  start.y = 0.0f;
  float yaw = float(glm::radians(o.yaw_deg));
  glm::vec3 to_sensor = glm::angleAxis(yaw, up) * forward;
  glm::vec3 sensor = start + float(o.distance_m) * to_sensor;
  sensor.y = float(o.sensor_height_m);
  glm::vec3 z_axis = -to_sensor;  // sensor looks at the performer; +z away from the sensor
  glm::vec3 x_axis = glm::cross(up, z_axis);
  // tilted about its x axis: looking down turns its view axis towards the floor, its up towards the performer
  const float pitch = float(glm::radians(o.pitch_deg));
  const glm::vec3 sensor_up = std::cos(pitch) * up + std::sin(pitch) * z_axis;
  z_axis = std::cos(pitch) * z_axis - std::sin(pitch) * up;
  glm::mat3 world_to_sensor = glm::transpose(glm::mat3(x_axis, sensor_up, z_axis));

  const double a = 0.7;  // AR(1) coefficient: Kinect jitter is correlated over a few frames
  const double innovation = std::sqrt(1.0 - a * a);
  std::array<glm::dvec3, kBodyJoints> noise{};
  std::array<int, kBodyJoints> dropout_left{};
  const double tan_h = std::tan(glm::radians(o.fov_h_deg / 2)), tan_v = std::tan(glm::radians(o.fov_v_deg / 2));
  const double p_start = o.dropout_rate_hz / o.fps;
  const double nan = std::numeric_limits<double>::quiet_NaN();

  const auto frames = std::size_t(std::floor(clip.duration_s() * o.fps + 1e-6)) + 1;
  std::vector<std::array<glm::vec3, kBodyJoints>> bodies(frames);
  for (std::size_t f = 0; f < frames; ++f) bodies[f] = body_at(double(f) / o.fps);
  if (o.in_place) {
    const long half = long(std::lround(0.5 * o.fps));
    std::vector<glm::vec3> drift(frames);
    for (long f = 0; f < long(frames); ++f) {
      glm::vec3 sum(0.0f);
      int count = 0;
      for (long k = std::max(0L, f - half); k <= std::min(long(frames) - 1, f + half); ++k, ++count)
        sum += bodies[std::size_t(k)][std::size_t(J::torso)];
      drift[std::size_t(f)] = sum / float(count) - start;
      drift[std::size_t(f)].y = 0.0f;
    }
    glm::vec3 drift0 = drift[0];
    for (std::size_t f = 0; f < frames; ++f)
      for (auto& p : bodies[f]) p -= drift[f] - drift0;
  }
  if (o.model) {
    stream.set_meta("sensor_model", o.model->name);
    simulate_with_model(stream, bodies, *o.model, o, world_to_sensor, sensor, rng);
    return stream;
  }
  for (std::size_t f = 0; f < frames; ++f) {
    double t = double(f) / o.fps;
    const auto& world = bodies[f];
    std::array<glm::vec3, kBodyJoints> cam{};
    for (std::size_t b = 0; b < kBodyJoints; ++b) cam[b] = world_to_sensor * (world[b] - sensor);

    BodyFrame frame;
    frame.time_s = t;
    for (std::size_t b = 0; b < kBodyJoints; ++b) {
      auto joint = J(b);
      float conf = 1.0f;
      const glm::vec3& p = cam[b];
      bool in_view = p.z > o.min_range_m && p.z < o.max_range_m && std::abs(p.x / p.z) < tan_h &&
                     std::abs(p.y / p.z) < tan_v;
      if (!in_view) conf = 0.0f;
      else if (occluded_by_torso(cam, joint)) conf = 0.5f;
      if (dropout_left[b] > 0) {
        --dropout_left[b];
        conf = 0.0f;
      } else if (uniform(rng) < p_start) {
        std::exponential_distribution<double> len(1.0 / (o.dropout_mean_s * o.fps));
        dropout_left[b] = std::max(1, int(std::lround(len(rng))));
        conf = 0.0f;
        --dropout_left[b];
      }
      double sigma = o.noise_m * (is_extremity(joint) ? o.extremity_noise_scale : 1.0) *
                     (conf == 0.5f ? o.inferred_noise_scale : 1.0);
      for (int k = 0; k < 3; ++k) noise[b][k] = a * noise[b][k] + innovation * sigma * gauss(rng);
      frame.confidence[b] = conf;
      if (conf == 0.0f) frame.positions[b] = glm::vec3(float(nan));
      else frame.positions[b] = p + glm::vec3(noise[b]);
    }
    stream.frames.push_back(frame);
  }
  return stream;
}

}  // namespace engine::anim
