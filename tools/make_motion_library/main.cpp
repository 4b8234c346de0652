// make_motion_library: writes the project's own embedded motion library (no copied data).
// Ten action classes performed by five synthetic performers who differ in height, proportions,
// tempo, energy and posture, with smooth per-performer "style" noise and cycle-to-cycle tempo and
// amplitude variation so no two cycles are the same. Performers 1-4 become BVH clips under
// assets/motion/ with a labels.csv; performer 5 is held out and becomes simulated Kinect body
// streams under assets/motion/streams/ (the default queries of the demo and tests).
// Feet are kept on the floor by placing the root so the lowest foot point touches y = 0, except
// in flight phases (jump, run, jumping jacks) where the action lifts the body.
//
//   make_motion_library OUT_DIR       (tools/demo.sh does not need to run it: the output is committed)

#include <engine/anim/body_map.hpp>
#include <engine/anim/kinect_sim.hpp>
#include <engine/assets/body_stream_io.hpp>
#include <engine/assets/bvh.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/main_guard.hpp>

#include <fmt/core.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace {

using engine::anim::Clip;
using engine::anim::Pose;
constexpr float kPi = 3.14159265358979f;
float rad(float deg) { return deg * kPi / 180.0f; }

struct Performer {
  int id;
  float height;       // metres
  float leg_ratio;    // leg length / height
  float arm_ratio;    // arm length / height
  float shoulder;     // shoulder half-width / height
  float tempo;        // cycle-rate multiplier
  float energy;       // amplitude multiplier
  float lean;         // habitual forward lean, degrees
  float arm_carry;    // habitual elbow bend, degrees
  unsigned seed;
};

const Performer kPerformers[] = {
    {1, 1.62f, 0.52f, 0.44f, 0.105f, 1.00f, 0.95f, 3.0f, 12.0f, 11},
    {2, 1.80f, 0.54f, 0.45f, 0.120f, 0.88f, 1.10f, 6.0f, 20.0f, 22},
    {3, 1.71f, 0.50f, 0.43f, 0.110f, 1.12f, 1.05f, 1.0f, 8.0f, 33},
    {4, 1.93f, 0.53f, 0.46f, 0.115f, 0.95f, 0.85f, 8.0f, 25.0f, 44},
    {5, 1.67f, 0.51f, 0.44f, 0.108f, 1.05f, 1.00f, 4.0f, 15.0f, 55},  // held out
};

enum J { hips, spine, spine1, neck, head, lsh, larm, lfore, lhand, rsh, rarm, rfore, rhand, lup, lleg, lfoot, ltoe, rup, rleg, rfoot, rtoe, kJoints };

engine::anim::Skeleton make_skeleton(const Performer& p) {
  const float h = p.height, leg = p.leg_ratio * h, arm = p.arm_ratio * h;
  const float thigh = 0.49f * leg, shin = 0.43f * leg, ankle = 0.08f * leg;
  const float trunk = h - leg - 0.13f * h;  // hips to head base
  engine::anim::SkeletonDesc d;
  d.names = {"Hips", "Spine", "Spine1", "Neck", "Head", "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand",
             "RightShoulder", "RightArm", "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
             "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"};
  d.parents = {-1, hips, spine, spine1, neck, spine1, lsh, larm, lfore, spine1, rsh, rarm, rfore, hips, lup, lleg, lfoot, hips, rup, rleg, rfoot};
  float sw = p.shoulder * h;
  // Facing +z, up +y: the performer's left is +x.
  d.offsets = {{0, leg, 0},
               {0, 0.30f * trunk, 0},
               {0, 0.35f * trunk, 0},
               {0, 0.35f * trunk, 0},
               {0, 0.06f * h, 0},
               {0.03f * h, 0.30f * trunk, 0},
               {sw - 0.03f * h, 0, 0},
               {0.46f * arm, 0, 0},
               {0.42f * arm, 0, 0},
               {-0.03f * h, 0.30f * trunk, 0},
               {-(sw - 0.03f * h), 0, 0},
               {-0.46f * arm, 0, 0},
               {-0.42f * arm, 0, 0},
               {0.055f * h, -0.03f * leg, 0},
               {0, -thigh, 0},
               {0, -shin, 0},
               {0, -ankle, 0.07f * h},
               {-0.055f * h, -0.03f * leg, 0},
               {0, -thigh, 0},
               {0, -shin, 0},
               {0, -ankle, 0.07f * h}};
  d.offsets[0].y = leg;
  d.end_sites.assign(kJoints, std::nullopt);
  d.end_sites[head] = glm::vec3(0, 0.12f * h, 0);
  d.end_sites[lhand] = glm::vec3(0.1f * arm, 0, 0);
  d.end_sites[rhand] = glm::vec3(-0.1f * arm, 0, 0);
  d.end_sites[ltoe] = glm::vec3(0, 0, 0.04f * h);
  d.end_sites[rtoe] = glm::vec3(0, 0, 0.04f * h);
  return engine::anim::Skeleton::create(d).value();
}

// Smooth noise: a few incommensurate sines with random phases; about unit amplitude.
struct Smooth {
  float f[3], ph[3];
  explicit Smooth(std::mt19937& rng) {
    std::uniform_real_distribution<float> fr(0.15f, 0.9f), pr(0.0f, 2 * kPi);
    for (int i = 0; i < 3; ++i) f[i] = fr(rng), ph[i] = pr(rng);
  }
  float operator()(float t) const {
    return 0.6f * std::sin(2 * kPi * f[0] * t + ph[0]) + 0.3f * std::sin(2 * kPi * f[1] * t + ph[1]) +
           0.2f * std::sin(2 * kPi * f[2] * t + ph[2]);
  }
};

// Joint angles of one frame, in degrees, before they become rotations.
struct Angles {
  float spine_flex = 0, spine_twist = 0, spine_side = 0, neck_flex = 0;
  float arm_flex[2] = {0, 0}, arm_abd[2] = {5, 5}, elbow[2] = {10, 10};  // [0] left, [1] right
  float arm_twist[2] = {0, 0};  // rotation of the upper arm about its own bone (turns the elbow's plane)
  float hip_flex[2] = {0, 0}, hip_abd[2] = {0, 0}, knee[2] = {0, 0}, ankle[2] = {0, 0};
  float pelvis_tilt = 0;  // forward tilt of the pelvis over the thighs (a stoop bends at the hips too)
  float yaw = 0;        // root heading
  float forward = 0;    // root travel along the heading, metres
  float lift = 0;       // height above the floor contact (flight), metres
  float crouch = 0;     // unused by placement (legs do it), kept for clarity
};

glm::vec3 arm_dir(float flex, float abd, float side) {
  float a = rad(flex), b = rad(abd);
  return glm::normalize(glm::vec3(side * std::sin(b) * std::cos(a) + 1e-4f * side, -std::cos(b) * std::cos(a), std::cos(b) * std::sin(a)));
}

glm::quat rotation_between(glm::vec3 from, glm::vec3 to) { return glm::rotation(glm::normalize(from), glm::normalize(to)); }

Pose to_pose(const engine::anim::Skeleton& s, const Angles& a) {
  Pose p = Pose::rest(s);
  auto& r = p.local_rotations;
  auto ax = [](float deg, glm::vec3 axis) { return glm::angleAxis(rad(deg), axis); };
  const glm::vec3 X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
  r[hips] = ax(a.yaw, Y);
  if (a.pelvis_tilt != 0) r[hips] = r[hips] * ax(a.pelvis_tilt, X);
  r[spine] = ax(0.5f * a.spine_flex, X) * ax(0.5f * a.spine_twist, Y) * ax(0.5f * a.spine_side, Z);
  r[spine1] = ax(0.5f * a.spine_flex, X) * ax(0.5f * a.spine_twist, Y) * ax(0.5f * a.spine_side, Z);
  r[neck] = ax(a.neck_flex, X);
  for (int side = 0; side < 2; ++side) {
    float sx = side == 0 ? 1.0f : -1.0f;
    J arm = side == 0 ? larm : rarm, fore = side == 0 ? lfore : rfore;
    r[arm] = rotation_between(glm::vec3(sx, 0, 0), arm_dir(a.arm_flex[side], a.arm_abd[side], sx));
    if (a.arm_twist[side] != 0) r[arm] = r[arm] * ax(a.arm_twist[side], X);  // a twist about X mirrors to itself
    r[fore] = ax(-sx * a.elbow[side], Y);
    J up = side == 0 ? lup : rup, leg = side == 0 ? lleg : rleg, foot = side == 0 ? lfoot : rfoot;
    r[up] = ax(-(a.hip_flex[side] + a.pelvis_tilt), X) * ax(sx * a.hip_abd[side], Z);  // thighs stay where hip_flex puts them
    r[leg] = ax(a.knee[side], X);
    r[foot] = ax(-a.ankle[side], X);
  }
  p.local_positions[hips] = glm::vec3(std::sin(rad(a.yaw)) * a.forward, s.offsets()[hips].y, std::cos(rad(a.yaw)) * a.forward);
  return p;
}

float pos(float x) { return x > 0 ? x : 0; }
float smoothstep(float e0, float e1, float x) {
  float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3 - 2 * t);
}

// An action: cycle length (s) and the angles at phase q in [0,1) of the cycle, time t, energy e.
struct Action {
  const char* name;
  float cycle_s;
  float duration_s;
  std::function<void(Angles&, float q, float e)> fn;
};

// How one take of the everyday library varies an action: v[i] in [-1, 1], drawn per take.
struct Variant {
  float v[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  float lerp(int i, float lo, float hi) const { return lo + (hi - lo) * 0.5f * (v[i] + 1.0f); }
};
struct EverydayAction {
  const char* label;  // the class, as the mocap libraries name it
  const char* name;   // the take's name
  float cycle_s;
  std::function<void(Angles&, float q, float e, const Variant&)> fn;
};

// Legs (and the opposite arm's swing) of a walking or running cycle at phase q.
void leg_cycle(Angles& a, float q, float hip_amp, float knee_amp, float knee_base) {
  for (int s = 0; s < 2; ++s) {
    float w = 2 * kPi * (q + 0.5f * float(s));
    a.hip_flex[s] = hip_amp * std::sin(w);
    a.knee[s] = knee_base + knee_amp * std::pow(pos(std::cos(w - 0.3f)), 1.5f);
    a.ankle[s] = 8.0f * std::sin(w - 0.8f);
    a.arm_flex[1 - s] = 0.8f * hip_amp * std::sin(w);
  }
}

std::vector<Action> actions() {
  return {
      {"walk", 1.1f, 5.0f, [=](Angles& a, float q, float e) {
         leg_cycle(a, q, 24 * e, 38 * e, 6);
         a.spine_twist = 6 * e * std::sin(2 * kPi * q);
         a.elbow[0] += 8, a.elbow[1] += 8;
       }},
      {"run", 0.70f, 4.0f, [=](Angles& a, float q, float e) {
         leg_cycle(a, q, 38 * e, 85 * e, 18);
         a.spine_flex += 12;
         a.elbow[0] = a.elbow[1] = 85;
         a.arm_flex[0] *= 1.3f, a.arm_flex[1] *= 1.3f;
         a.lift = 0.06f * e * pos(std::sin(4 * kPi * q - 0.5f));
         a.spine_twist = 10 * e * std::sin(2 * kPi * q);
       }},
      {"jump", 1.6f, 5.0f, [](Angles& a, float q, float e) {
         float crouch = smoothstep(0.0f, 0.3f, q) * (1 - smoothstep(0.3f, 0.42f, q)) +
                        0.7f * smoothstep(0.72f, 0.8f, q) * (1 - smoothstep(0.8f, 1.0f, q));
         float flight = q > 0.42f && q < 0.74f ? std::sin(kPi * (q - 0.42f) / 0.32f) : 0.0f;
         for (int s = 0; s < 2; ++s) {
           a.hip_flex[s] = 70 * crouch * e + 10 * flight;
           a.knee[s] = 110 * crouch * e + 15 * flight;
           a.ankle[s] = -25 * crouch + 20 * flight;
           a.arm_flex[s] = -40 * crouch + 150 * flight * e;
           a.elbow[s] = 20;
         }
         a.spine_flex = 35 * crouch;
         a.lift = 0.35f * e * flight;
       }},
      {"crouch", 2.6f, 5.5f, [](Angles& a, float q, float e) {
         float d = 0.5f - 0.5f * std::cos(2 * kPi * q);
         d = smoothstep(0.0f, 1.0f, d);
         for (int s = 0; s < 2; ++s) {
           a.hip_flex[s] = 95 * d * e;
           a.knee[s] = 125 * d * e;
           a.ankle[s] = -30 * d;
           a.arm_flex[s] = 75 * d;
           a.elbow[s] = 20 + 30 * d;
           a.hip_abd[s] = 8 * d;
         }
         a.spine_flex = 30 * d;
       }},
      {"kick", 1.5f, 5.0f, [](Angles& a, float q, float e) {
         float chamber = smoothstep(0.1f, 0.35f, q) * (1 - smoothstep(0.55f, 0.8f, q));
         float snap = smoothstep(0.3f, 0.42f, q) * (1 - smoothstep(0.45f, 0.6f, q));
         a.hip_flex[1] = 85 * chamber * e;
         a.knee[1] = 100 * chamber * (1 - snap) + 5;
         a.ankle[1] = -20 * snap;
         a.knee[0] = 12 + 10 * chamber;
         a.hip_flex[0] = -5 * chamber;
         a.spine_flex = -12 * chamber;
         for (int s = 0; s < 2; ++s) a.arm_flex[s] = 40, a.elbow[s] = 100, a.arm_abd[s] = 25 + 15 * chamber;
       }},
      {"punch", 0.9f, 4.5f, [](Angles& a, float q, float e) {
         int arm = q < 0.5f ? 0 : 1;
         float qq = std::fmod(q * 2, 1.0f);
         float ext = smoothstep(0.0f, 0.3f, qq) * (1 - smoothstep(0.45f, 0.9f, qq));
         for (int s = 0; s < 2; ++s) {
           a.arm_flex[s] = 45, a.elbow[s] = 125, a.arm_abd[s] = 15;
           a.knee[s] = 18, a.hip_flex[s] = 12;
         }
         a.arm_flex[arm] = 45 + 42 * ext * e;
         a.elbow[arm] = 125 - 115 * ext * e;
         a.arm_abd[arm] = 15 - 10 * ext;
         a.spine_twist = (arm == 0 ? -1.0f : 1.0f) * 18 * ext * e;
         a.spine_flex = 8;
       }},
      {"wave", 0.55f, 4.5f, [](Angles& a, float q, float e) {
         a.arm_abd[1] = 150;
         a.arm_flex[1] = 15;
         a.elbow[1] = 55 + 28 * e * std::sin(2 * kPi * q);
         a.spine_side = -4 * std::sin(2 * kPi * q);
         a.neck_flex = -5;
       }},
      {"throw", 1.9f, 5.0f, [](Angles& a, float q, float e) {
         float wind = smoothstep(0.05f, 0.4f, q) * (1 - smoothstep(0.45f, 0.58f, q));
         float release = smoothstep(0.45f, 0.58f, q) * (1 - smoothstep(0.7f, 1.0f, q));
         a.arm_abd[1] = 30 + 70 * wind + 20 * release;
         a.arm_flex[1] = -40 * wind + 110 * release * e;
         a.elbow[1] = 20 + 90 * wind - 10 * release;
         a.arm_flex[0] = 50 * wind - 10 * release;
         a.spine_twist = 30 * wind * e - 25 * release * e;
         a.spine_flex = -8 * wind + 25 * release;
         a.hip_flex[0] = 25 * release, a.knee[0] = 20 * release + 8;
         a.hip_flex[1] = -15 * release, a.knee[1] = 10;
       }},
      {"bow", 2.8f, 5.6f, [](Angles& a, float q, float e) {
         float d = smoothstep(0.05f, 0.4f, q) * (1 - smoothstep(0.6f, 0.95f, q));
         a.spine_flex = 60 * d * e;
         a.neck_flex = 15 * d;
         for (int s = 0; s < 2; ++s) a.hip_flex[s] = 20 * d, a.arm_flex[s] = 10 * d, a.arm_abd[s] = 4;
       }},
      {"jumping_jacks", 1.0f, 5.0f, [](Angles& a, float q, float e) {
         float open = 0.5f - 0.5f * std::cos(2 * kPi * q);
         for (int s = 0; s < 2; ++s) {
           a.arm_abd[s] = 10 + 160 * open * e;
           a.elbow[s] = 15 + 10 * open;
           a.hip_abd[s] = 3 + 14 * open * e;
           a.knee[s] = 10 + 12 * (1 - std::abs(std::sin(2 * kPi * q)));
         }
         a.lift = 0.07f * e * std::abs(std::sin(2 * kPi * q));
       }},
  };
}

// The everyday library: actions as people do them in front of a sensor, from a standing rest with
// the arms down, on the spot (there is no room to travel), one repetition at a time, each take
// varied (Variant) in amplitude, height, arm carriage and tempo. `active` in each action is the
// share of its cycle spent moving; the rest of the cycle is the rest pose.
float active_phase(float q, float active) { return std::min(q / active, 1.0f); }

std::vector<EverydayAction> everyday_actions() {
  return {
      {"walk", "walk_in_place", 1.1f, [](Angles& a, float q, float e, const Variant& v) {
         leg_cycle(a, q, v.lerp(0, 18, 34) * e, v.lerp(1, 30, 70) * e, 5);
         const float swing = v.lerp(2, 0.3f, 1.1f);
         a.arm_flex[0] *= swing, a.arm_flex[1] *= swing;
         a.elbow[0] += v.lerp(3, 0, 25), a.elbow[1] += v.lerp(3, 0, 25);
       }},
      {"run", "jog_in_place", 0.7f, [](Angles& a, float q, float e, const Variant& v) {
         const float vigour = v.lerp(5, 0.3f, 1.0f);  // from a gentle jog, the feet barely leaving the floor
         leg_cycle(a, q, v.lerp(0, 25, 45) * e * vigour, v.lerp(1, 55, 100) * e * vigour, 15 * vigour);
         a.spine_flex += v.lerp(2, 0, 10);
         a.elbow[0] = a.elbow[1] = v.lerp(3, 65, 100);
         a.arm_flex[0] *= 1.3f / vigour, a.arm_flex[1] *= 1.3f / vigour;  // the arms swing whatever the legs do
         a.lift = v.lerp(4, 0.02f, 0.07f) * e * vigour * pos(std::sin(4 * kPi * q - 0.5f));
       }},
      {"kick", "kick", 1.9f, [](Angles& a, float q, float e, const Variant& v) {
         const float qa = active_phase(q, v.lerp(3, 0.5f, 0.8f));
         float chamber = smoothstep(0.1f, 0.35f, qa) * (1 - smoothstep(0.55f, 0.85f, qa));
         float snap = smoothstep(0.3f, 0.42f, qa) * (1 - smoothstep(0.45f, 0.6f, qa));
         const bool side_kick = v.v[7] > 0.3f;  // about one kick in three goes out to the side
         a.hip_flex[1] = (side_kick ? 15.0f : v.lerp(0, 45, 95)) * chamber * e;
         if (side_kick) a.hip_abd[1] = v.lerp(0, 35, 65) * chamber * e;
         a.knee[1] = v.lerp(1, 30, 100) * chamber * (1 - snap) + 5;
         a.ankle[1] = -20 * snap;
         a.knee[0] = 8 + 10 * chamber;
         a.hip_flex[0] = -5 * chamber;
         a.spine_flex += -v.lerp(6, 0, 15) * chamber;
         for (int s = 0; s < 2; ++s) {
           a.arm_flex[s] = v.lerp(2, 0, 20), a.elbow[s] = v.lerp(2, 10, 40);  // arms down, as people kick
           a.arm_abd[s] = v.lerp(4, 8, 20) + v.lerp(5, 0, 20) * chamber;
         }
       }},
      {"punch", "punch", 1.2f, [](Angles& a, float q, float e, const Variant& v) {
         const bool alternate = v.v[3] > 0.3f;
         const int arm = alternate && q >= 0.5f ? 0 : 1;
         const float qq = alternate ? std::fmod(q * 2, 1.0f) : q;
         const float qa = active_phase(qq, v.lerp(4, 0.5f, 0.85f));
         const float ext = smoothstep(0.0f, 0.3f, qa) * (1 - smoothstep(0.45f, 0.9f, qa));
         // most people punch from the arms down, a few from a guard; the other arm stays lower
         const float guard = std::pow(v.lerp(2, 0, 1), 2.0f);
         for (int s = 0; s < 2; ++s) {
           const float g = alternate || s == arm ? guard : 0.3f * guard;
           a.arm_flex[s] = 10 + 35 * g, a.elbow[s] = 15 + 110 * g, a.arm_abd[s] = 8 + 7 * g;
           a.knee[s] = 5 + 13 * guard, a.hip_flex[s] = 4 + 8 * guard;
         }
         const bool side_punch = v.v[6] > 0.3f;  // a punch out to the side (side-boxing)
         const float flex0 = a.arm_flex[arm], elbow0 = a.elbow[arm], abd0 = a.arm_abd[arm];
         a.arm_flex[arm] = flex0 + ((side_punch ? v.lerp(0, 5, 25) : v.lerp(0, 80, 110)) - flex0) * ext;  // always ends extended
         a.elbow[arm] = elbow0 + (v.lerp(5, 5, 20) - elbow0) * ext;
         a.arm_abd[arm] = abd0 + ((side_punch ? v.lerp(7, 80, 95) : 5.0f) - abd0) * ext;
         a.spine_twist += (arm == 0 ? -1.0f : 1.0f) * v.lerp(1, 10, 45) * ext * e;
       }},
      {"throw", "throw_overhand", 2.2f, [](Angles& a, float q, float e, const Variant& v) {
         const float qa = active_phase(q, v.lerp(3, 0.6f, 0.9f));
         float wind = smoothstep(0.05f, 0.4f, qa) * (1 - smoothstep(0.45f, 0.58f, qa));
         float release = smoothstep(0.45f, 0.58f, qa) * (1 - smoothstep(0.7f, 1.0f, qa));
         const float w = v.lerp(0, 0.6f, 1.2f), r = v.lerp(1, 0.7f, 1.1f), step = v.lerp(2, 0, 1);
         a.arm_abd[1] = 10 + 85 * wind + 40 * release * w;
         a.arm_flex[1] = -25 * wind * w + 100 * release * r * e;
         a.elbow[1] = 15 + 95 * wind;
         a.arm_twist[1] = -90 * wind;  // the forearm turns up: the hand behind the head
         a.arm_flex[0] = 50 * wind * w - 10 * release;
         a.spine_twist += (-30 * wind * w + 25 * release) * e;  // the throwing shoulder goes back, then comes through
         a.spine_flex += -8 * wind + v.lerp(4, 10, 30) * release;
         a.hip_flex[0] = 25 * release * step, a.knee[0] = 20 * release * step + 5;
         a.hip_flex[1] = -15 * release * step, a.knee[1] = 8;
       }},
      {"wave", "wave", 0.6f, [](Angles& a, float q, float e, const Variant& v) {
         const float osc = std::sin(2 * kPi * q);
         if (v.v[6] > 0.33f) {  // a horizontal wave: the arm in front at shoulder height, swung side to side
           a.arm_flex[1] = v.lerp(1, 60, 90);
           a.arm_abd[1] = 15 + v.lerp(4, 15, 35) * osc * e;
           a.elbow[1] = v.lerp(2, 15, 45) + 10 * osc;
         } else {  // a high wave, with one hand or (about one wave in three) both
           const bool both = v.v[6] < -0.33f;
           for (int s = both ? 0 : 1; s < 2; ++s) {
             // abduction is mirrored per side already: the same osc makes two hands wave in mirror image
             a.arm_abd[s] = v.lerp(0, 110, 165) + v.lerp(4, 0, 15) * osc * e;
             a.arm_flex[s] = v.lerp(1, 0, 40);
             a.elbow[s] = v.lerp(2, 30, 70) + v.lerp(3, 12, 35) * e * osc;
           }
           if (!both) a.spine_side += -v.lerp(5, 0, 5) * osc;
         }
         a.neck_flex += -5;
       }},
      {"raise_arms", "raise_arms", 2.6f, [](Angles& a, float q, float e, const Variant& v) {
         const float qa = active_phase(q, v.lerp(3, 0.6f, 0.9f));
         const float up = smoothstep(0.0f, 0.3f, qa) * (1 - smoothstep(0.65f, 1.0f, qa));
         const float target = v.lerp(1, 150, 175) * std::min(e, 1.0f);
         const bool sideways = v.v[0] > 0;  // up at the sides, else up in front
         for (int s = 0; s < 2; ++s) {
           a.arm_abd[s] = sideways ? 5 + (target - 5) * up : 0;  // past 90 degrees of flexion an abduction would cross the arms
           a.arm_flex[s] = sideways ? v.lerp(4, 0, 20) * up : target * up;
           a.elbow[s] = v.lerp(2, 5, 25);
         }
         a.neck_flex += -5 * up;
       }},
      {"pick_up", "pick_up", 3.0f, [](Angles& a, float q, float e, const Variant& v) {
         const float qa = active_phase(q, v.lerp(3, 0.7f, 0.95f));
         const float d = smoothstep(0.05f, 0.4f, qa) * (1 - smoothstep(0.6f, 0.95f, qa));
         const float squat = v.lerp(0, 0, 1);
         const float stoop = (95 - 35 * squat) * d * std::min(e, 1.1f);  // trunk over thighs, half at the hips
         a.pelvis_tilt = 0.5f * stoop;
         a.spine_flex += 0.5f * stoop;
         for (int s = 0; s < 2; ++s) {
           a.hip_flex[s] = (25 + 65 * squat) * d;
           a.hip_abd[s] = v.lerp(4, 5, 20) * squat * d;  // the knees part in a squat
           a.knee[s] = (10 + 105 * squat) * d;
           a.ankle[s] = -25 * squat * d;
         }
         // a hanging arm turns backwards with the trunk: flexing it by the stoop points it down again
         a.arm_flex[1] = stoop + v.lerp(1, 0, 25) * d, a.elbow[1] = 10;
         a.arm_flex[0] = v.lerp(2, 0.3f, 1.0f) * stoop;
         a.neck_flex += 10 * d;
       }},
      {"bow", "bow", 2.9f, [](Angles& a, float q, float e, const Variant& v) {
         const float qa = active_phase(q, v.lerp(2, 0.7f, 0.95f));
         float d = smoothstep(0.05f, 0.4f, qa) * (1 - smoothstep(0.6f, 0.95f, qa));
         const float depth = v.lerp(0, 35, 75) * d * e;
         a.pelvis_tilt = v.lerp(3, 0.2f, 0.6f) * depth;
         a.spine_flex += depth - a.pelvis_tilt;
         a.neck_flex += 15 * d;
         for (int s = 0; s < 2; ++s) a.hip_flex[s] = v.lerp(1, 5, 25) * d, a.arm_flex[s] = 10 * d, a.arm_abd[s] = 4;
       }},
      {"crouch", "duck", 2.4f, [](Angles& a, float q, float e, const Variant& v) {
         const float qa = active_phase(q, v.lerp(2, 0.6f, 0.9f));
         const float d = smoothstep(0.0f, 0.3f, qa) * (1 - smoothstep(0.75f, 1.0f, qa));  // down, held, up
         const float depth = v.lerp(0, 0.6f, 1.1f) * e;
         for (int s = 0; s < 2; ++s) {
           a.hip_flex[s] = 95 * d * depth;
           a.hip_abd[s] = v.lerp(4, 8, 25) * d;  // the knees part in a squat
           a.knee[s] = 120 * d * depth;
           a.ankle[s] = -30 * d * depth;
           a.arm_flex[s] = v.lerp(1, -20, 60) * d;
           a.elbow[s] = 20 + v.lerp(3, 10, 90) * d;
         }
         a.spine_flex += 30 * d;
       }},
      {"jump", "jump_in_place", 1.8f, [](Angles& a, float q, float e, const Variant& v) {
         const float qa = active_phase(q, v.lerp(2, 0.6f, 0.9f));
         float crouch = smoothstep(0.0f, 0.3f, qa) * (1 - smoothstep(0.3f, 0.42f, qa)) +
                        0.7f * smoothstep(0.72f, 0.8f, qa) * (1 - smoothstep(0.8f, 1.0f, qa));
         float flight = qa > 0.42f && qa < 0.74f ? std::sin(kPi * (qa - 0.42f) / 0.32f) : 0.0f;
         const float depth = v.lerp(0, 0.5f, 1.0f);
         for (int s = 0; s < 2; ++s) {
           a.hip_flex[s] = 70 * crouch * depth * e + 10 * flight;
           a.knee[s] = 110 * crouch * depth * e + 15 * flight;
           a.ankle[s] = -25 * crouch + 20 * flight;
           a.arm_flex[s] = -40 * crouch + v.lerp(1, 30, 150) * flight * e;
           a.elbow[s] = 20;
         }
         a.spine_flex += 35 * crouch * depth;
         a.lift = v.lerp(3, 0.1f, 0.35f) * e * flight;
       }},
      {"jumping_jacks", "jumping_jacks", 1.0f, [](Angles& a, float q, float e, const Variant& v) {
         float open = 0.5f - 0.5f * std::cos(2 * kPi * q);
         for (int s = 0; s < 2; ++s) {
           a.arm_abd[s] = 10 + v.lerp(0, 110, 165) * open * std::min(e, 1.0f);
           a.elbow[s] = 15 + 10 * open;
           a.hip_abd[s] = 3 + v.lerp(1, 8, 16) * open * e;
           a.knee[s] = 10 + 12 * (1 - std::abs(std::sin(2 * kPi * q)));
         }
         a.lift = v.lerp(2, 0.02f, 0.08f) * e * std::abs(std::sin(2 * kPi * q));
       }},
  };
}

// One everyday performer, drawn from `rng`: children (1.05-1.40 m, shorter legs for their height)
// about one time in four, else adults of 1.50-1.98 m.
Performer everyday_performer(int id, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto in = [&](float lo, float hi) { return lo + (hi - lo) * u(rng); };
  Performer p{};
  p.id = id;
  const bool child = u(rng) < 0.25f;
  p.height = child ? in(1.05f, 1.40f) : in(1.50f, 1.98f);
  p.leg_ratio = child ? in(0.45f, 0.49f) : in(0.49f, 0.55f);
  p.arm_ratio = in(0.42f, 0.46f);
  p.shoulder = child ? in(0.10f, 0.115f) : in(0.10f, 0.125f);
  p.tempo = in(0.8f, 1.25f);
  p.energy = in(0.75f, 1.15f);
  p.lean = in(0.0f, 8.0f);
  p.arm_carry = in(5.0f, 25.0f);
  p.seed = unsigned(rng());
  return p;
}

// What perform_take needs of an action.
struct Take {
  std::string clip_name;
  float duration_s;
  float cycle_s;
  bool travels;
  float stride;  // metres per cycle when travelling
  bool mirror;   // performed with the other side (a left-handed performer)
  std::function<void(Angles&, float q, float e)> fn;
};

// Left and right swapped: the mirror image of a pose about the body's sagittal plane.
void mirror_angles(Angles& a) {
  std::swap(a.arm_flex[0], a.arm_flex[1]), std::swap(a.arm_abd[0], a.arm_abd[1]), std::swap(a.elbow[0], a.elbow[1]);
  std::swap(a.arm_twist[0], a.arm_twist[1]);
  std::swap(a.hip_flex[0], a.hip_flex[1]), std::swap(a.hip_abd[0], a.hip_abd[1]), std::swap(a.knee[0], a.knee[1]);
  std::swap(a.ankle[0], a.ankle[1]);
  a.spine_twist = -a.spine_twist, a.spine_side = -a.spine_side, a.yaw = -a.yaw;
}

Clip perform_take(const Performer& p, const Take& take, std::mt19937& rng, double fps);

Clip perform(const Performer& p, const Action& act, double fps) {
  std::mt19937 rng(p.seed * 131u + unsigned(std::hash<std::string>{}(act.name) & 0xffff));
  Take take;
  take.clip_name = fmt::format("p{}_{}", p.id, act.name);
  take.duration_s = act.duration_s * (1.0f + 0.1f * (float(p.id % 3) - 1.0f));
  take.cycle_s = act.cycle_s;
  take.travels = std::string(act.name) == "walk" || std::string(act.name) == "run";
  take.stride = p.height * p.leg_ratio * (std::string(act.name) == "run" ? 2.4f : 1.45f);
  take.mirror = false;
  take.fn = act.fn;
  return perform_take(p, take, rng, fps);
}

Clip perform_take(const Performer& p, const Take& take, std::mt19937& rng, double fps) {
  Clip clip;
  clip.name = take.clip_name;
  clip.skeleton = make_skeleton(p);
  clip.fps = fps;
  const float dur = take.duration_s;
  const auto frames = std::size_t(dur * float(fps)) + 1;
  clip.resize(frames);
  std::vector<Smooth> style;
  for (int i = 0; i < 24; ++i) style.emplace_back(rng);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const float base_rate = p.tempo / take.cycle_s;
  const float start_phase = 0.15f * (u(rng) + 1.0f);
  float phase = start_phase, forward = 0.0f;
  const float stride = take.stride;
  const bool travels = take.travels;
  int cycle = -1;
  float cycle_energy = p.energy;
  for (std::size_t f = 0; f < frames; ++f) {
    float t = float(f) / float(fps);
    float dt = 1.0f / float(fps);
    if (int(std::floor(phase)) != cycle) {  // new cycle: new amplitude
      cycle = int(std::floor(phase));
      cycle_energy = p.energy * (1.0f + 0.08f * u(rng));
    }
    Angles a;
    a.spine_flex = p.lean + 2.0f * style[0](t);
    a.elbow[0] = a.elbow[1] = p.arm_carry;
    float q = phase - std::floor(phase);
    take.fn(a, q, cycle_energy);
    // personal style: small smooth deviations on every angle
    a.spine_flex += 2.5f * style[1](t);
    a.spine_twist += 3.0f * style[2](t);
    a.spine_side += 2.0f * style[3](t);
    a.neck_flex += 4.0f * style[4](t);
    for (int s = 0; s < 2; ++s) {
      a.arm_flex[s] += 4.0f * style[size_t(5 + s)](t);
      a.arm_abd[s] += 3.0f * style[size_t(7 + s)](t);
      a.elbow[s] = std::max(0.0f, a.elbow[s] + 5.0f * style[size_t(9 + s)](t));
      a.hip_flex[s] += 2.0f * style[size_t(11 + s)](t);
      a.knee[s] = std::max(0.0f, a.knee[s] + 2.0f * style[size_t(13 + s)](t));
      a.hip_abd[s] += 1.5f * style[size_t(15 + s)](t);
    }
    a.yaw = 8.0f * style[17](t);
    if (take.mirror) mirror_angles(a);
    if (travels) a.forward = forward;
    clip.set_pose(f, to_pose(clip.skeleton, a));
    // feet on the floor: lift the root so the lowest foot point is at `lift`
    auto gp = engine::anim::global_positions(clip.skeleton, clip.pose(f));
    float lowest = 1e9f;
    for (J j : {lfoot, rfoot, ltoe, rtoe}) lowest = std::min(lowest, gp[j].y - (j == lfoot || j == rfoot ? 0.02f * p.height : 0.0f));
    clip.local_positions(f, hips).y += a.lift - lowest;
    // cycle rate wanders a little (people are not metronomes)
    float rate = base_rate * (1.0f + 0.06f * style[18](t));
    phase += rate * dt;
    forward += stride * rate * dt * (travels ? 1.0f : 0.0f);
  }
  return clip;
}

// `performers` everyday performers, each doing every everyday action once: OUT_DIR/eN_name.bvh
// and OUT_DIR/labels.csv. The same count gives the same files (fixed seeds).
int write_everyday(int performers, const std::filesystem::path& out) {
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    std::fprintf(stderr, "make_motion_library: error: cannot create %s: %s\n", out.c_str(), ec.message().c_str());
    return 1;
  }
  std::string labels = "file,subject,class,description\n";
  std::mt19937 people(20261221u);
  int written = 0;
  for (int i = 0; i < performers; ++i) {
    const Performer p = everyday_performer(101 + i, people);
    std::mt19937 rng(p.seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    const bool left_handed = u(rng) < -0.5f;
    for (const auto& act : everyday_actions()) {
      Variant v;
      for (float& x : v.v) x = u(rng);
      Take take;
      take.clip_name = fmt::format("e{}_{}", p.id, act.name);
      take.duration_s = 5.0f + 0.8f * u(rng);
      take.cycle_s = act.cycle_s * (1.0f + 0.15f * u(rng));
      take.travels = false;  // everyday takes are done on the spot
      take.stride = 0;
      take.mirror = left_handed;
      take.fn = [&act, v](Angles& a, float q, float e) { act.fn(a, q, e, v); };
      std::mt19937 take_rng{unsigned(rng())};
      Clip clip = perform_take(p, take, take_rng, 30.0);
      const auto rel = clip.name + ".bvh";
      if (auto s = engine::assets::bvh_save(out / rel, clip, 100.0); !s) {
        std::fprintf(stderr, "make_motion_library: error: %s\n", s.error().message.c_str());
        return 1;
      }
      labels += fmt::format("{},{},{},everyday performer {} ({:.2f} m{}) {}\n", rel, p.id, act.label, p.id, p.height,
                            left_handed ? " left-handed" : "", act.name);
      ++written;
    }
  }
  if (auto s = engine::core::write_file_atomic(out / "labels.csv", labels); !s) {
    std::fprintf(stderr, "make_motion_library: error: cannot write %s: %s\n", (out / "labels.csv").c_str(),
                 s.error().message.c_str());
    return 1;
  }
  // takes of an earlier, larger run would be indexed beside these with labels from their file names
  std::vector<std::string> take_names;
  for (const auto& act : everyday_actions()) take_names.push_back(std::string(act.name) + ".bvh");
  int removed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(out, ec)) {
    const std::string name = entry.path().filename().string();
    // ours: e<digits>_<an everyday take>.bvh; anything else in the folder is left alone
    std::size_t k = 1;
    while (k < name.size() && std::isdigit(static_cast<unsigned char>(name[k]))) ++k;
    bool ours = name.size() > 5 && name[0] == 'e' && k > 1 && k < name.size() && name[k] == '_';
    if (ours) {
      ours = false;
      for (const auto& t : take_names) ours |= name.compare(k + 1, std::string::npos, t) == 0;
    }
    if (ours && entry.is_regular_file(ec) && labels.find("\n" + name + ",") == std::string::npos)
      removed += std::filesystem::remove(entry.path(), ec) ? 1 : 0;
  }
  std::printf("wrote %d everyday clips of %d performers under %s%s\n", written, performers, out.c_str(),
              removed ? fmt::format(" (removed {} takes of an earlier run)", removed).c_str() : "");
  return 0;
}

int run(int argc, char** argv) {
  const char* usage =
      "usage: make_motion_library OUT_DIR                    (the embedded library, e.g. assets/motion)\n"
      "       make_motion_library --everyday COUNT OUT_DIR   (COUNT everyday performers, 1 to 200; the build writes 16)\n";
  if (argc == 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::printf("%s", usage);
    return 0;
  }
  if (argc == 4 && std::string(argv[1]) == "--everyday") {
    char* end = nullptr;
    const long n = std::strtol(argv[2], &end, 10);
    if (end == argv[2] || *end != '\0' || n < 1 || n > 200) {
      std::fprintf(stderr, "make_motion_library: error: --everyday: performer count must be 1 to 200, got '%.40s'\n", argv[2]);
      return 2;
    }
    if (argv[3][0] == '\0' || argv[3][0] == '-') {
      std::fprintf(stderr, "%s", usage);
      return 2;
    }
    return write_everyday(int(n), argv[3]);
  }
  // an option where the folder belongs (`--everyday` alone, a typo) is never taken for a folder
  // name, nor is an empty one (it would write into the current folder)
  if (argc != 2 || argv[1][0] == '-' || argv[1][0] == '\0') {
    std::fprintf(stderr, "%s", usage);
    return 2;
  }
  std::filesystem::path out = argv[1];
  std::error_code ec;
  std::filesystem::create_directories(out / "clips", ec);
  std::filesystem::create_directories(out / "streams", ec);
  if (ec) {
    std::fprintf(stderr, "make_motion_library: error: cannot create %s: %s\n", out.c_str(), ec.message().c_str());
    return 1;
  }
  std::string labels = "file,subject,class,description\n";
  std::string stream_labels = "file,subject,class,description\n";
  int written = 0;
  for (const auto& p : kPerformers) {
    for (const auto& act : actions()) {
      Clip clip = perform(p, act, 30.0);
      std::string desc = fmt::format("synthetic performer {} ({:.2f} m) {}", p.id, p.height, act.name);
      if (p.id <= 4) {
        auto rel = fmt::format("clips/{}.bvh", clip.name);
        if (auto s = engine::assets::bvh_save(out / rel, clip, 100.0); !s) {
          std::fprintf(stderr, "make_motion_library: error: %s\n", s.error().message.c_str());
          return 1;
        }
        labels += fmt::format("{},{},{},{}\n", rel, p.id, act.name, desc);
      } else {
        auto mapping = engine::anim::body_map_auto(clip.skeleton).value();
        engine::anim::KinectSimOptions o;
        o.seed = 1000u + unsigned(written);
        o.yaw_deg = 10.0 * std::sin(double(written));
        auto stream = engine::anim::kinect_simulate(clip, mapping, o);
        stream.set_meta("label", act.name);
        stream.set_meta("subject", std::to_string(p.id));
        auto rel = fmt::format("streams/{}.csv", clip.name);
        if (auto s = engine::assets::body_stream_save(out / rel, stream); !s) {
          std::fprintf(stderr, "make_motion_library: error: %s\n", s.error().message.c_str());
          return 1;
        }
        stream_labels += fmt::format("{}.csv,{},{},{}\n", clip.name, p.id, act.name, desc + " (simulated Kinect)");
      }
      ++written;
    }
  }
  auto s1 = engine::core::write_file_atomic(out / "labels.csv", labels);
  auto s2 = engine::core::write_file_atomic(out / "streams" / "labels.csv", stream_labels);
  if (!s1 || !s2) {
    std::fprintf(stderr, "make_motion_library: error: cannot write labels\n");
    return 1;
  }
  std::printf("wrote %d clips and streams under %s\n", written, out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return engine::core::guarded_main("make_motion_library", [&] { return run(argc, argv); });
}
