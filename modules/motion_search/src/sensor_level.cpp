#include <motion_search/sensor_level.hpp>

#include <motion_search/feature_layout.hpp>

#include <glm/gtc/quaternion.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace motion_search {

using engine::anim::BodyFrame;
using J = engine::anim::BodyJoint;

namespace {
// Joints trusted for the vertical: tracked, not inferred (NiTE's and the datasets' 0.5) or lost.
bool trusted(const BodyFrame& f, J j) { return joint_present(f, j) && f.conf(j) > 0.5f; }

float angle_deg(glm::vec3 a, glm::vec3 b) {
  const float la = glm::length(a), lb = glm::length(b);
  if (!(la > 1e-6f) || !(lb > 1e-6f)) return 180.0f;
  return glm::degrees(std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0f, 1.0f)));
}

float median(std::vector<float>& v) {
  const auto mid = v.begin() + long(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  float m = *mid;
  if (v.size() % 2 == 0) m = 0.5f * (m + *std::max_element(v.begin(), mid));
  return m;
}
}  // namespace

glm::mat3 SensorLevel::rotation() const {
  if (!applies) return glm::mat3(1.0f);
  const glm::vec3 y(0, 1, 0);
  const glm::vec3 axis = glm::cross(up, y);
  const float s = glm::length(axis);
  if (!(s > 1e-7f)) return glm::mat3(1.0f);
  const float angle = std::atan2(s, glm::dot(up, y));
  return glm::mat3_cast(glm::angleAxis(angle, axis / s));
}

std::optional<SensorLevel> sensor_level_estimate(std::span<const BodyFrame> frames, const SensorLevelOptions& o) {
  thread_local std::vector<float> xs, zs;  // reused: a warm query does not allocate
  xs.clear();
  zs.clear();
  // angles compared as cosines (no acos per frame); a degenerate vector gives NaN, which fails every test
  auto cos_of = [](double deg) { return float(std::cos(glm::radians(deg))); };
  const float straight = cos_of(o.straight_knee_deg), parallel = cos_of(o.parallel_thighs_deg),
              upright = cos_of(o.upright_trunk_deg), max_tilt = cos_of(o.max_tilt_deg);
  auto cos_between = [](glm::vec3 a, glm::vec3 b) {
    const float l = glm::length(a) * glm::length(b);
    return l > 1e-12f ? glm::dot(a, b) / l : std::numeric_limits<float>::quiet_NaN();
  };
  for (const BodyFrame& f : frames) {
    bool all = true;
    for (J j : {J::neck, J::left_hip, J::right_hip, J::left_knee, J::right_knee, J::left_foot, J::right_foot})
      all = all && trusted(f, j);
    if (!all) continue;
    const glm::vec3 lt = f[J::left_hip] - f[J::left_knee], rt = f[J::right_hip] - f[J::right_knee];
    const glm::vec3 ls = f[J::left_foot] - f[J::left_knee], rs = f[J::right_foot] - f[J::right_knee];
    if (!(cos_between(lt, ls) <= straight) || !(cos_between(rt, rs) <= straight)) continue;  // knees straight
    if (!(cos_between(lt, rt) >= parallel)) continue;
    const glm::vec3 legs = glm::normalize(lt) + glm::normalize(rt);
    const glm::vec3 trunk = f[J::neck] - 0.5f * (f[J::left_hip] + f[J::right_hip]);
    if (!(cos_between(trunk, legs) >= upright)) continue;
    const float len = glm::length(trunk);
    const glm::vec3 u = trunk / len;
    if (!(u.y >= max_tilt)) continue;
    xs.push_back(u.x);
    zs.push_back(u.z);
  }
  if (xs.size() < std::max<std::size_t>(1, o.min_frames)) return std::nullopt;
  SensorLevel level;
  level.frames_used = xs.size();
  const float x = median(xs), z = median(zs);
  level.up = glm::vec3(x, std::sqrt(std::max(0.0f, 1.0f - x * x - z * z)), z);
  level.up = glm::normalize(level.up);
  level.tilt_deg = angle_deg(level.up, glm::vec3(0, 1, 0));
  level.applies = level.tilt_deg >= o.min_tilt_deg;
  return level;
}

void level_frames(std::span<const BodyFrame> frames, const SensorLevel& level, std::vector<BodyFrame>& out) {
  const glm::mat3 r = level.rotation();
  out.assign(frames.begin(), frames.end());
  for (BodyFrame& f : out)
    for (auto& p : f.positions) p = r * p;
}

}  // namespace motion_search
