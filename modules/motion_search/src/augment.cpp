#include <motion_search/augment.hpp>

#include <motion_search/feature_layout.hpp>

#include <algorithm>
#include <cmath>

namespace motion_search {
namespace {

using engine::anim::BodyFrame;
using J = engine::anim::BodyJoint;

constexpr double kAverageS = 1.0;


// The torso's floor position averaged over +-kAverageS / 2 around each frame (hip centre when the torso is missing).
std::vector<glm::vec3> travel_path(std::span<const BodyFrame> frames) {
  const std::size_t n = frames.size();
  std::vector<glm::vec3> p(n, glm::vec3(0.0f));
  std::vector<bool> ok(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& f = frames[i];
    if (joint_present(f, J::torso)) p[i] = f[J::torso], ok[i] = true;
    else if (joint_present(f, J::left_hip) && joint_present(f, J::right_hip)) p[i] = 0.5f * (f[J::left_hip] + f[J::right_hip]), ok[i] = true;
    p[i].y = 0.0f;
  }
  std::vector<glm::vec3> m(n, glm::vec3(0.0f));
  std::size_t lo = 0, hi = 0, count = 0;
  glm::vec3 sum(0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    while (hi < n && frames[hi].time_s <= frames[i].time_s + 0.5 * kAverageS) {
      if (ok[hi]) sum += p[hi], ++count;
      ++hi;
    }
    while (lo < i && frames[lo].time_s < frames[i].time_s - 0.5 * kAverageS) {
      if (ok[lo]) sum -= p[lo], --count;
      ++lo;
    }
    m[i] = count ? sum / float(count) : (i ? m[i - 1] : glm::vec3(0.0f));
  }
  return m;
}

// Knee for a hip-to-foot vector v (two-bone IK, bending toward `bend`).
glm::vec3 knee_for(glm::vec3 hip, glm::vec3 v, float thigh, float shank, glm::vec3 bend) {
  float d = std::clamp(glm::length(v), 1e-4f, thigh + shank - 1e-5f);
  glm::vec3 u = glm::length(v) > 1e-6f ? v / glm::length(v) : glm::vec3(0, -1, 0);
  float cos_a = std::clamp((thigh * thigh + d * d - shank * shank) / (2.0f * thigh * d), -1.0f, 1.0f);
  glm::vec3 p = bend - glm::dot(bend, u) * u;
  p = glm::length(p) > 1e-6f ? glm::normalize(p) : glm::vec3(0, 0, 1);
  return hip + thigh * (cos_a * u + std::sqrt(std::max(0.0f, 1.0f - cos_a * cos_a)) * p);
}

}  // namespace

double body_travel_speed(std::span<const BodyFrame> frames) {
  if (frames.size() < 2) return 0.0;
  auto m = travel_path(frames);
  double dist = 0.0;
  for (std::size_t i = 1; i < m.size(); ++i) dist += glm::length(m[i] - m[i - 1]);
  double dur = frames.back().time_s - frames.front().time_s;
  return dur > 0 ? dist / dur : 0.0;
}

std::vector<BodyFrame> on_the_spot(std::span<const BodyFrame> frames) {
  if (body_travel_speed(frames) < kMinTravelSpeed) return {};
  auto m = travel_path(frames);
  const std::size_t n = frames.size();
  std::vector<BodyFrame> out(frames.begin(), frames.end());
  const glm::vec3 up(0, 1, 0);
  glm::vec3 dir(0, 0, 1);
  for (std::size_t i = 0; i < n; ++i) {
    // direction of travel from the smoothed path (kept when it stalls)
    std::size_t a = i > 0 ? i - 1 : i, b = i + 1 < n ? i + 1 : i;
    glm::vec3 dm = m[b] - m[a];
    if (glm::length(dm) > 1e-5f) dir = glm::normalize(dm);
    const glm::vec3 side = glm::cross(up, dir);
    BodyFrame& f = out[i];
    const glm::vec3 shift = m[i] - m[0];
    for (auto& p : f.positions) p -= shift;
    struct Leg { J hip, knee, foot; };
    for (Leg leg : {Leg{J::left_hip, J::left_knee, J::left_foot}, Leg{J::right_hip, J::right_knee, J::right_foot}}) {
      if (!joint_present(f, leg.hip) || !joint_present(f, leg.knee) || !joint_present(f, leg.foot)) continue;
      const glm::vec3 hip = f[leg.hip];
      const float thigh = glm::length(f[leg.knee] - hip), shank = glm::length(f[leg.foot] - f[leg.knee]);
      if (!(thigh > 1e-3f) || !(shank > 1e-3f)) continue;  // a degenerate leg stays as it is
      const glm::vec3 v = f[leg.foot] - hip;
      const float along = glm::dot(v, dir), across = glm::dot(v, side), vert = glm::dot(v, up);
      const float len2 = glm::dot(v, v);
      const float new_along = kOnTheSpotSwing * along;
      float new_vert = std::sqrt(std::max(0.0f, len2 - new_along * new_along - across * across));
      if (vert > 0.0f) new_vert = -new_vert;  // the foot above the hip (a high kick) stays above
      const glm::vec3 nv = new_along * dir + across * side - new_vert * up;
      f[leg.foot] = hip + nv;
      f[leg.knee] = knee_for(hip, nv, thigh, shank, dir);
    }
  }
  return out;
}

}  // namespace motion_search
