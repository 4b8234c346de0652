// Mapping by the structure of the rest pose, for skeletons whose joint names say nothing
// ("leg_joint_L_2", "j17"). Everything is measured on world positions from forward kinematics
// of the rest pose, so a rotated armature root (-90 deg about x, as Blender exports) or a node
// scale of 100 changes nothing.
//
// 1. Hips: a joint with three or more limb subtrees, one of which (the spine) holds a joint
//    where two arms and the neck branch off (the upper chest), and two of which (the legs) have
//    about the same reach. When several joints qualify (a hand with fingers, a head with eyes
//    and a jaw also branch), the one whose legs + spine + arms span the most wins.
// 2. Upright: the spine (hips -> upper chest) must point against the legs (hips -> feet) within
//    50 degrees; a quadruped's spine is level while its legs hang down, so the Fox is refused
//    here. "Up" is the mean of the two directions.
// 3. Chains: each limb's main path (into the child whose subtree reaches farthest) from the
//    limb's first joint; shoulder/elbow/wrist and hip/knee/ankle are the three joints along it
//    whose segment proportions fit a human's best (forearm ~0.8 upper arm, shin ~ thigh; little
//    beyond the wrist or ankle; little before the shoulder or hip), so clavicles, inline twist
//    bones, fingers and toes are skipped by geometry, not by index. Joints named "twist" or
//    "roll" are helpers and are only taken when nothing else fits.
// 4. Left and right: the facing is where the toes point (the leg path's joints past the ankles),
//    else glTF's convention, +z (or -y when +z is "up", as in a Z-up file); the character's left
//    is up x facing, and the leg (and arm) whose joints lie on that side is the left one. A
//    mirrored skeleton therefore swaps left and right, and one turned to face -z does not.

#include "body_map_internal.hpp"

#include <engine/anim/body_map.hpp>
#include <engine/anim/pose.hpp>
#include <engine/core/log.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

namespace engine::anim {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// a limb path longer than this is cut (the three picks are searched over all triples of it)
constexpr std::size_t kMaxChainJoints = 32;
// the spine against the legs: more than this from straight up is not standing
constexpr float kMaxSpineTiltDeg = 50.0f;

struct RestGeometry {
  const Skeleton& s;
  std::vector<glm::vec3> gp;
  std::vector<glm::quat> gr;
  std::vector<std::vector<int>> kids;
  std::vector<float> reach;  ///< farthest distance of a joint in j's subtree from j's parent
  std::vector<bool> helper;  ///< a twist/roll helper bone by its name
  std::vector<std::size_t> sizes;  ///< joints in j's subtree, j included

  explicit RestGeometry(const Skeleton& skeleton) : s(skeleton) {
    const std::size_t n = s.size();
    gp.resize(n);
    gr.resize(n);
    forward_kinematics(gp, gr, s, Pose::rest(s));
    kids.resize(n);
    reach.assign(n, 0.0f);
    helper.assign(n, false);
    for (std::size_t j = 0; j < n; ++j) {
      if (s.parent(j) >= 0) kids[std::size_t(s.parent(j))].push_back(int(j));
      std::string lower;
      for (char c : s.name(j)) lower += char(std::tolower(static_cast<unsigned char>(c)));
      helper[j] = lower.find("twist") != std::string::npos || lower.find("roll") != std::string::npos;
    }
    sizes.assign(n, 1);
    for (std::size_t j = n; j-- > 0;)  // parents precede children
      if (s.parent(j) >= 0) sizes[std::size_t(s.parent(j))] += sizes[j];
    for (std::size_t d = 0; d < n; ++d)
      for (int c = int(d); s.parent(std::size_t(c)) >= 0; c = s.parent(std::size_t(c)))
        reach[std::size_t(c)] =
            std::max(reach[std::size_t(c)], glm::length(gp[d] - gp[std::size_t(s.parent(std::size_t(c)))]));
  }

  const glm::vec3& at(int j) const { return gp[std::size_t(j)]; }

  /// Children of j that carry a limb: reach above `fraction` of j's largest child's reach.
  std::vector<int> limbs(int j, float fraction) const {
    float most = 0.0f;
    for (int c : kids[std::size_t(j)]) most = std::max(most, reach[std::size_t(c)]);
    std::vector<int> out;
    if (!(most > 0.0f)) return out;
    for (int c : kids[std::size_t(j)])
      if (reach[std::size_t(c)] > fraction * most) out.push_back(c);
    return out;
  }

  std::vector<int> subtree(int root) const {
    std::vector<int> out, stack{root};
    while (!stack.empty()) {
      int j = stack.back();
      stack.pop_back();
      out.push_back(j);
      for (int c : kids[std::size_t(j)]) stack.push_back(c);
    }
    return out;
  }

  /// From `start`, into the child whose subtree reaches farthest, to a leaf (at most kMaxChainJoints).
  std::vector<int> main_path(int start) const {
    std::vector<int> path{start};
    for (int j = start; path.size() < kMaxChainJoints;) {
      int next = -1;
      for (int c : kids[std::size_t(j)])
        if (next < 0 || reach[std::size_t(c)] > reach[std::size_t(next)]) next = c;
      if (next < 0 || !(reach[std::size_t(next)] > 0.0f)) break;
      path.push_back(next);
      j = next;
    }
    return path;
  }
};

// Two of `options` that look like a left/right pair: reaches within 30% of each other, scored by
// the shorter reach times (shorter / longer)^4, so a matched pair of legs beats a leg paired
// with a tail a little longer. Only the eight longest options are paired (a joint may have many
// children). A limb has at least three joints along its main path (so IK targets and pole
// bones beside the legs are no legs).
std::optional<std::array<int, 2>> best_pair(const RestGeometry& g, std::vector<int> options) {
  std::erase_if(options, [&](int c) { return g.main_path(c).size() < 3; });
  std::sort(options.begin(), options.end(), [&](int a, int b) { return g.reach[std::size_t(a)] > g.reach[std::size_t(b)]; });
  if (options.size() > 8) options.resize(8);
  std::optional<std::array<int, 2>> best;
  float best_score = 0.0f;
  for (std::size_t a = 0; a < options.size(); ++a)
    for (std::size_t b = a + 1; b < options.size(); ++b) {
      float ra = g.reach[std::size_t(options[a])], rb = g.reach[std::size_t(options[b])];
      float lo = std::min(ra, rb), hi = std::max(ra, rb);
      const float similar = lo / hi, score = lo * similar * similar * similar * similar;
      if (lo < 0.7f * hi || !(score > best_score)) continue;
      best_score = score;
      best = std::array<int, 2>{options[a], options[b]};
    }
  return best;
}

// The upper chest: the shallowest joint in the spine subtree with three or more limb children.
int find_chest(const RestGeometry& g, int spine_child) {
  std::vector<int> level{spine_child};
  while (!level.empty()) {
    for (int j : level)
      if (g.limbs(j, 1e-4f).size() >= 3) return j;
    std::vector<int> next;
    for (int j : level)
      for (int c : g.kids[std::size_t(j)]) next.push_back(c);
    level = std::move(next);
  }
  return -1;
}

struct Candidate {
  int hips = -1, chest = -1, neck = -1;
  std::array<int, 2> legs{-1, -1}, arms{-1, -1};  ///< first joints of each limb (children of hips / chest)
  std::size_t joints = 0;  ///< joints in the legs' and the spine's subtrees
  float span = 0.0f;       ///< shorter leg's reach + hips to chest + shorter arm's reach
};

// How far the search got, for the message when no candidate is complete.
enum class Progress { nothing, hips, chest };

struct Pick {
  int first = -1, mid = -1, last = -1;  ///< shoulder/elbow/wrist or hip/knee/ankle
  float beyond = 0.0f;                  ///< path length past `last`
  glm::vec3 beyond_dir{0.0f};           ///< from `last` to the path's end
};

struct Proportions {
  float mid_ratio;   ///< expected second segment / first (forearm / upper arm, shin / thigh)
  float beyond_max;  ///< most path past the third joint, in second segments (hand + fingers, toes)
  float before_max;  ///< most distance from the limb's origin to the first joint, in first segments
  float first_share; ///< expected first segment / the reference length (upper arm / leg), 0: none
  bool leg;          ///< the third joint sits low (an ankle) and the rest pose's leg is about straight
};

// The three joints of a limb path that fit the proportions best (see the file comment).
std::optional<Pick> pick_three(const RestGeometry& g, const std::vector<int>& path, const glm::vec3& origin,
                               const Proportions& p, const glm::vec3& up, float reference) {
  const std::size_t n = path.size();
  if (n < 3) return std::nullopt;
  std::vector<float> along(n, 0.0f);  // path length from path[0]
  for (std::size_t i = 1; i < n; ++i) along[i] = along[i - 1] + glm::length(g.at(path[i]) - g.at(path[i - 1]));
  float lowest = kInf;
  for (int j : g.subtree(path[0])) lowest = std::min(lowest, glm::dot(g.at(j), up));
  auto over = [](float value, float limit, float sigma) { return value > limit ? (value - limit) * (value - limit) / (sigma * sigma) : 0.0f; };
  float best_cost = kInf;
  Pick best;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      for (std::size_t k = j + 1; k < n; ++k) {
        const glm::vec3 a = g.at(path[i]), b = g.at(path[j]), c = g.at(path[k]);
        const float first = glm::length(b - a), second = glm::length(c - b);
        if (!(first > 1e-6f) || !(second > 1e-6f)) continue;
        const float ratio_miss = std::log(second / first / p.mid_ratio) / 0.3f;
        float cost = ratio_miss * ratio_miss;
        cost += over((along[n - 1] - along[k]) / second, p.beyond_max, 0.2f);
        cost += over(glm::length(a - origin) / first, p.before_max, 0.2f);
        if (p.first_share > 0.0f && reference > 0.0f) {
          const float share_miss = std::log(first / reference / p.first_share) / 0.3f;
          cost += share_miss * share_miss;
        }
        if (p.leg) {
          // the ankle is low, and the shin carries on the thigh's line (a toe taken for the
          // ankle bends the "shin" forward by the foot's length)
          cost += over((glm::dot(c, up) - lowest) / second, 0.35f, 0.15f);
          const float bend = std::acos(std::clamp(glm::dot((b - a) / first, (c - b) / second), -1.0f, 1.0f));
          cost += (bend / glm::radians(30.0f)) * (bend / glm::radians(30.0f));
        }
        for (std::size_t x : {i, j, k})
          if (g.helper[std::size_t(path[x])]) cost += 4.0f;
        if (cost < best_cost) {
          best_cost = cost;
          best = {path[i], path[j], path[k], along[n - 1] - along[k], g.at(path[n - 1]) - c};
        }
      }
  if (best.first < 0) return std::nullopt;
  return best;
}

glm::vec3 across(const glm::vec3& v, const glm::vec3& up) { return v - glm::dot(v, up) * up; }

// A candidate's mapping, or why it is not a standing humanoid.
core::Result<BodyMapping> map_candidate(const RestGeometry& g, const Candidate& best) {
  const Skeleton& skeleton = g.s;
  // upright: spine against legs
  std::array<std::vector<int>, 2> leg_paths{g.main_path(best.legs[0]), g.main_path(best.legs[1])};
  const glm::vec3 hips = g.at(best.hips);
  const glm::vec3 feet = 0.5f * (g.at(leg_paths[0].back()) + g.at(leg_paths[1].back()));
  if (!(glm::length(g.at(best.chest) - hips) > 0.0f) || !(glm::length(feet - hips) > 0.0f))
    return core::fail(core::ErrorCode::not_found, "not a humanoid: the spine or the legs from '{}' have no length in the rest pose",
                      skeleton.name(std::size_t(best.hips)));
  const glm::vec3 spine_dir = glm::normalize(g.at(best.chest) - hips);
  const glm::vec3 leg_dir = glm::normalize(feet - hips);
  const float tilt_deg = glm::degrees(std::acos(std::clamp(glm::dot(spine_dir, -leg_dir), -1.0f, 1.0f)));
  const glm::vec3 up = glm::normalize(spine_dir - leg_dir);
  // human proportions (Drillis & Contini): shin ~ thigh, forearm ~0.8 upper arm, upper arm ~0.38
  // of the leg (hip to ankle)
  const Proportions leg_prop{1.0f, 0.8f, 0.6f, 0.0f, true}, arm_prop{0.8f, 1.1f, 1.0f, 0.38f, false};
  std::array<Pick, 2> legs, arms;
  float leg_length = 0.0f;
  for (int side = 0; side < 2; ++side) {
    auto leg = pick_three(g, leg_paths[std::size_t(side)], hips, leg_prop, up, 0.0f);
    if (!leg)
      return core::fail(core::ErrorCode::not_found, "not a humanoid: the leg from '{}' has fewer than three joints (hip, knee, ankle)",
                        skeleton.name(std::size_t(best.legs[std::size_t(side)])));
    legs[std::size_t(side)] = *leg;
    leg_length += 0.5f * (glm::length(g.at(leg->mid) - g.at(leg->first)) + glm::length(g.at(leg->last) - g.at(leg->mid)));
  }
  for (int side = 0; side < 2; ++side) {
    auto arm = pick_three(g, g.main_path(best.arms[std::size_t(side)]), g.at(best.chest), arm_prop, up, leg_length);
    if (!arm)
      return core::fail(core::ErrorCode::not_found,
                        "not a humanoid: the arm from '{}' has fewer than three joints (shoulder, elbow, hand)",
                        skeleton.name(std::size_t(best.arms[std::size_t(side)])));
    arms[std::size_t(side)] = *arm;
  }
  // standing: the spine upright against the legs, and hands above the knees (in any rest pose a
  // person's wrists hang at least to mid-thigh; a quadruped's front paws stand on the ground)
  // (heights along the legs alone: a leaning spine must not lift the front paws)
  const float knees = -0.5f * (glm::dot(g.at(legs[0].mid), leg_dir) + glm::dot(g.at(legs[1].mid), leg_dir));
  const bool arms_to_ground =
      std::max(-glm::dot(g.at(arms[0].last), leg_dir), -glm::dot(g.at(arms[1].last), leg_dir)) < knees;
  const bool leaning = !(tilt_deg <= kMaxSpineTiltDeg);
  if (leaning || arms_to_ground) {
    std::string why;
    if (leaning)
      why = fmt::format("its spine ('{}' to '{}') is {:.0f} degrees from upright against its legs (at most {:.0f})",
                        skeleton.name(std::size_t(best.hips)), skeleton.name(std::size_t(best.chest)), tilt_deg,
                        kMaxSpineTiltDeg);
    if (arms_to_ground)
      why += fmt::format("{}its front limbs ('{}', '{}') reach lower than its knees", why.empty() ? "" : " and ",
                         skeleton.name(std::size_t(arms[0].first)), skeleton.name(std::size_t(arms[1].first)));
    return core::fail(core::ErrorCode::not_found,
                      "not a humanoid: {} (a four-legged animal?); a humanoid needs two legs going down, a spine going "
                      "up to the head and two arms from the upper chest",
                      why);
  }

  // facing: the toes, else glTF's +z (-y for a Z-up file)
  glm::vec3 forward(0.0f);
  float foot_scale = 0.0f;
  for (const auto& leg : legs) {
    forward += across(leg.beyond_dir, up);
    foot_scale += glm::length(g.at(leg.last) - g.at(leg.mid));
  }
  if (!(glm::length(forward) > 0.1f * foot_scale)) {
    forward = across(glm::vec3(0, 0, 1), up);
    if (glm::length(forward) < 0.5f) forward = across(glm::vec3(0, -1, 0), up);
  }
  forward = glm::normalize(forward);
  const glm::vec3 left_dir = glm::cross(up, forward);
  auto centre = [&](const Pick& p) { return g.at(p.first) + g.at(p.mid) + g.at(p.last); };
  if (glm::dot(centre(legs[0]) - centre(legs[1]), left_dir) < 0.0f) std::swap(legs[0], legs[1]);
  if (glm::dot(centre(arms[0]) - centre(arms[1]), left_dir) < 0.0f) std::swap(arms[0], arms[1]);

  BodyMapping m;
  m.method = BodyMapMethod::structure;
  auto set = [&](BodyJoint b, int joint) { m.sources[std::size_t(b)] = {joint, glm::vec3(0.0f)}; };
  using J = BodyJoint;
  set(J::left_hip, legs[0].first), set(J::left_knee, legs[0].mid), set(J::left_foot, legs[0].last);
  set(J::right_hip, legs[1].first), set(J::right_knee, legs[1].mid), set(J::right_foot, legs[1].last);
  set(J::left_shoulder, arms[0].first), set(J::left_elbow, arms[0].mid), set(J::left_hand, arms[0].last);
  set(J::right_shoulder, arms[1].first), set(J::right_elbow, arms[1].mid), set(J::right_hand, arms[1].last);
  set(J::neck, best.neck);
  // the head: the next joint up the neck's path; a neck with nothing above carries the head
  // centre 0.9 of the chest->neck bone above itself (as the name mapping does for DeepMimic)
  const auto head_path = g.main_path(best.neck);
  if (head_path.size() >= 2) {
    set(J::head, head_path[1]);
  } else {
    const glm::vec3 above = 0.9f * (g.at(best.neck) - g.at(best.chest));
    m.sources[std::size_t(J::head)] = {best.neck, glm::inverse(g.gr[std::size_t(best.neck)]) * above};
  }
  int torso = detail::body_pick_torso(skeleton, best.neck, legs[0].first, legs[1].first, g.gp);
  set(J::torso, torso >= 0 ? torso : best.chest);
  return m;
}

}  // namespace

core::Result<BodyMapping> body_map_structure(const Skeleton& skeleton) {
  if (skeleton.empty()) return core::fail(core::ErrorCode::not_found, "not a humanoid: the skeleton has no joints");
  const RestGeometry g(skeleton);
  std::vector<Candidate> found;
  Progress progress = Progress::nothing;
  std::string partial_hips;
  for (std::size_t h = 0; h < skeleton.size(); ++h) {
    auto limbs = g.limbs(int(h), 0.02f);
    if (limbs.size() < 3) continue;
    // the spine and the legs are among the eight longest limbs (a joint may have thousands)
    std::sort(limbs.begin(), limbs.end(), [&](int a, int b) { return g.reach[std::size_t(a)] > g.reach[std::size_t(b)]; });
    if (limbs.size() > 8) limbs.resize(8);
    for (int spine : limbs) {
      std::vector<int> others;
      for (int c : limbs)
        if (c != spine) others.push_back(c);
      auto legs = best_pair(g, others);
      if (!legs) continue;
      if (progress == Progress::nothing) progress = Progress::hips, partial_hips = skeleton.name(h);
      int chest = find_chest(g, spine);
      if (chest < 0) continue;
      auto arms = best_pair(g, g.limbs(chest, 1e-4f));
      if (!arms) continue;
      progress = Progress::chest;
      // the neck: of the chest's other limbs, the one reaching farthest along hips -> chest
      const glm::vec3 spine_dir = g.at(chest) - g.at(int(h));
      int neck = -1;
      float neck_height = -kInf;
      for (int c : g.limbs(chest, 1e-4f)) {
        if (c == (*arms)[0] || c == (*arms)[1]) continue;
        float height = -kInf;
        for (int d : g.subtree(c)) height = std::max(height, glm::dot(g.at(d) - g.at(chest), spine_dir));
        if (height > neck_height) neck_height = height, neck = c;
      }
      if (neck < 0) continue;
      const float span = std::min(g.reach[std::size_t((*legs)[0])], g.reach[std::size_t((*legs)[1])]) +
                         glm::length(spine_dir) +
                         std::min(g.reach[std::size_t((*arms)[0])], g.reach[std::size_t((*arms)[1])]);
      const std::size_t joints = g.sizes[std::size_t((*legs)[0])] + g.sizes[std::size_t((*legs)[1])] + g.sizes[std::size_t(spine)];
      found.push_back({int(h), chest, neck, *legs, *arms, joints, span});
    }
  }
  if (found.empty()) {
    if (progress == Progress::nothing)
      return core::fail(core::ErrorCode::not_found, "not a humanoid: no joint where two legs and a spine meet");
    return core::fail(core::ErrorCode::not_found,
                      "not a humanoid: '{}' branches into two limbs (read as legs), but no joint up its spine where two arms and a neck branch off",
                      partial_hips);
  }

  // the largest candidate that stands (most joints, then the widest span: the true hips hold
  // the whole body, a chest taken for hips only the upper body); when none stands, why the
  // largest does not
  std::sort(found.begin(), found.end(), [](const Candidate& x, const Candidate& y) {
    return x.joints != y.joints ? x.joints > y.joints : x.span > y.span;
  });
  if (found.size() > 8) found.resize(8);
  std::optional<core::Error> first_error;
  for (const auto& candidate : found) {
    auto m = map_candidate(g, candidate);
    if (m) return m;
    core::log_debug("body_map_structure: hips '{}' ({} joints, span {:.3g}) rejected: {}",
                    skeleton.name(std::size_t(candidate.hips)), candidate.joints, candidate.span, m.error().message);
    if (!first_error) first_error = m.error();
  }
  return core::unexpected(*first_error);
}

}  // namespace engine::anim
