#include <engine/anim/kinect_sim.hpp>

#include <fmt/core.h>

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

// Ray from the sensor origin to p against triangle (a, b, c): distance along the ray where it
// crosses, or infinity (Moller-Trumbore).
float ray_triangle(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  glm::vec3 dir = glm::normalize(p);
  glm::vec3 e1 = b - a, e2 = c - a;
  glm::vec3 h = glm::cross(dir, e2);
  float det = glm::dot(e1, h);
  if (std::abs(det) < 1e-9f) return std::numeric_limits<float>::infinity();
  float inv = 1.0f / det;
  glm::vec3 s = -a;
  float u = inv * glm::dot(s, h);
  if (u < 0.0f || u > 1.0f) return std::numeric_limits<float>::infinity();
  glm::vec3 q = glm::cross(s, e1);
  float v = inv * glm::dot(dir, q);
  if (v < 0.0f || u + v > 1.0f) return std::numeric_limits<float>::infinity();
  float t = inv * glm::dot(e2, q);
  return t > 0.0f ? t : std::numeric_limits<float>::infinity();
}

// The torso as the sensor sees it: the quad of shoulders and hips, widened a little for the
// body's thickness and arms' roots. A joint behind it (farther along the same ray) is occluded.
bool occluded_by_torso(const std::array<glm::vec3, kBodyJoints>& p, J joint) {
  if (is_trunk(joint)) return false;
  glm::vec3 ls = p[std::size_t(J::left_shoulder)], rs = p[std::size_t(J::right_shoulder)];
  glm::vec3 lh = p[std::size_t(J::left_hip)], rh = p[std::size_t(J::right_hip)];
  glm::vec3 centre = 0.25f * (ls + rs + lh + rh);
  auto widen = [&](glm::vec3 v) { return centre + 1.15f * (v - centre); };
  ls = widen(ls), rs = widen(rs), lh = widen(lh), rh = widen(rh);
  const glm::vec3& q = p[std::size_t(joint)];
  float dist = glm::length(q);
  float t = std::min(ray_triangle(q, ls, rs, rh), ray_triangle(q, ls, rh, lh));
  return t < dist - 0.06f;  // the joint lies at least 6 cm behind the torso surface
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
  glm::mat3 world_to_sensor = glm::transpose(glm::mat3(x_axis, up, z_axis));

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
