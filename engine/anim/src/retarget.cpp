#include <engine/anim/retarget.hpp>

#include <algorithm>
#include <cmath>

namespace engine::anim {
namespace {

using J = BodyJoint;

glm::vec3 at(const std::array<glm::vec3, kBodyJoints>& b, J j) { return b[std::size_t(j)]; }

// Orthonormal pelvis frame: x = the body's right, y = up the spine, z = forward.
glm::mat3 pelvis_frame(const std::array<glm::vec3, kBodyJoints>& b) {
  glm::vec3 right = at(b, J::right_hip) - at(b, J::left_hip);
  glm::vec3 up = at(b, J::neck) - 0.5f * (at(b, J::left_hip) + at(b, J::right_hip));
  up = glm::normalize(up);
  right = glm::normalize(right - glm::dot(right, up) * up);
  glm::vec3 fwd = glm::cross(up, right);
  return glm::mat3(right, up, fwd);
}

float leg_length(const std::array<glm::vec3, kBodyJoints>& b) {
  auto leg = [&](J h, J k, J f) { return glm::length(at(b, k) - at(b, h)) + glm::length(at(b, f) - at(b, k)); };
  return 0.5f * (leg(J::left_hip, J::left_knee, J::left_foot) + leg(J::right_hip, J::right_knee, J::right_foot));
}

// The bones swung to match, parent before child: (target joint that rotates, its body point, the child body point).
struct Bone {
  J from, to;
};
// For an upper arm or thigh (index into kBones), the bone below its hinge (forearm, shank): the
// upper bone is also turned about its own axis so the hinge bends in the source's plane, which
// carries the upper arm's twist over and leaves the elbow or knee a pure bend; -1 otherwise.
constexpr int kHingeChild[] = {-1, -1, 3, -1, 5, -1, 7, -1, 9, -1};
constexpr Bone kBones[] = {
    {J::torso, J::neck},        {J::neck, J::head},
    {J::left_shoulder, J::left_elbow},   {J::left_elbow, J::left_hand},
    {J::right_shoulder, J::right_elbow}, {J::right_elbow, J::right_hand},
    {J::left_hip, J::left_knee},         {J::left_knee, J::left_foot},
    {J::right_hip, J::right_knee},       {J::right_knee, J::right_foot},
};

// The target in its rest pose, measured once per retarget: globals, its 15-joint body, the
// pelvis frame and the leg length the source is scaled to.
struct RestBody {
  Pose rest;
  std::vector<glm::vec3> gp;
  std::vector<glm::quat> gr;
  std::array<glm::vec3, kBodyJoints> body;
  glm::mat3 frame;
  float leg = 0.0f;
  float pelvis_above_hips = 0.0f;  ///< rest pelvis height over the rest hip centre
};

RestBody rest_body(const Retargeter& rt) {
  const Skeleton& ts = rt.target;
  RestBody r;
  r.rest = Pose::rest(ts);
  r.gp.resize(ts.size());
  r.gr.resize(ts.size());
  forward_kinematics(r.gp, r.gr, ts, r.rest);
  r.body = body_positions(rt.target_map, r.gp, r.gr);
  r.frame = pelvis_frame(r.body);
  r.leg = leg_length(r.body);
  r.pelvis_above_hips = r.gp[std::size_t(rt.target_pelvis)].y - 0.5f * (at(r.body, J::left_hip).y + at(r.body, J::right_hip).y);
  return r;
}

// The per-frame step shared by clips and live bodies. `pose` starts as the rest pose; the pelvis
// takes the orientation of the body's pelvis frame (sb is already turned into the character's
// heading) and stands at pelvis_world; then each bone, parents first, is swung to the body's
// direction. A bone with an untracked end (tracked given and false) keeps hold's local rotation.
void pose_from_body(Pose& pose, const Retargeter& rt, const RestBody& rb, const std::array<glm::vec3, kBodyJoints>& sb,
                    glm::vec3 pelvis_world, const std::array<bool, kBodyJoints>* tracked, const Pose* hold,
                    std::vector<glm::vec3>& gp, std::vector<glm::quat>& gr, bool hinge_twist = true) {
  const Skeleton& ts = rt.target;
  const auto& tmap = rt.target_map;
  // pelvis orientation: the target's rest pelvis frame turned into the source's current one
  glm::mat3 rot = pelvis_frame(sb) * glm::transpose(rb.frame);
  glm::quat pelvis_global = glm::normalize(glm::quat_cast(rot)) * rb.gr[std::size_t(rt.target_pelvis)];
  int pp = ts.parent(std::size_t(rt.target_pelvis));
  glm::quat parent_global = pp >= 0 ? rb.gr[std::size_t(pp)] : glm::quat(1, 0, 0, 0);
  pose.local_rotations[std::size_t(rt.target_pelvis)] = glm::normalize(glm::inverse(parent_global) * pelvis_global);
  glm::vec3 parent_pos = pp >= 0 ? rb.gp[std::size_t(pp)] : glm::vec3(0.0f);
  pose.local_positions[std::size_t(rt.target_pelvis)] = glm::inverse(parent_global) * (pelvis_world - parent_pos);
  // swing each bone, parents first, to the source's direction
  for (std::size_t bi = 0; bi < std::size(kBones); ++bi) {
    const Bone& b = kBones[bi];
    const auto& src_a = tmap.sources[std::size_t(b.from)];
    const auto& src_b = tmap.sources[std::size_t(b.to)];
    int j = src_a.joint;
    if (j < 0 || j == rt.target_pelvis) continue;
    if (tracked && !((*tracked)[std::size_t(b.from)] && (*tracked)[std::size_t(b.to)])) {
      if (hold) pose.local_rotations[std::size_t(j)] = hold->local_rotations[std::size_t(j)];
      continue;
    }
    forward_kinematics(gp, gr, ts, pose);
    glm::vec3 pa = gp[std::size_t(j)] + gr[std::size_t(j)] * src_a.local_offset;
    glm::vec3 pb = gp[std::size_t(src_b.joint)] + gr[std::size_t(src_b.joint)] * src_b.local_offset;
    glm::vec3 cur = pb - pa, want = at(sb, b.to) - at(sb, b.from);
    if (glm::length(cur) < 1e-6f || glm::length(want) < 1e-6f) continue;
    glm::quat swing = glm::rotation(glm::normalize(cur), glm::normalize(want));
    if (const int ci = kHingeChild[bi]; hinge_twist && ci >= 0) {
      // twist about the bone so the bone below bends in the source's plane (both bent 10+ degrees)
      const Bone& c = kBones[ci];
      const auto& src_c = tmap.sources[std::size_t(c.to)];
      const bool child_seen = !tracked || (*tracked)[std::size_t(c.to)];
      if (child_seen && src_c.joint >= 0) {
        const glm::vec3 pc = gp[std::size_t(src_c.joint)] + gr[std::size_t(src_c.joint)] * src_c.local_offset;
        const glm::vec3 u = glm::normalize(want);
        const glm::vec3 below_now = swing * (pc - pb), below_want = at(sb, c.to) - at(sb, c.from);
        const glm::vec3 tp = below_now - glm::dot(below_now, u) * u, sp = below_want - glm::dot(below_want, u) * u;
        constexpr float kBent = 0.17f;  // sin 10 degrees
        if (glm::length(tp) > kBent * glm::length(below_now) && glm::length(sp) > kBent * glm::length(below_want))
        {
          const glm::vec3 a = glm::normalize(tp), c2 = glm::normalize(sp);
          swing = glm::angleAxis(std::atan2(glm::dot(glm::cross(a, c2), u), glm::dot(a, c2)), u) * swing;
        }
      }
    }
    glm::quat new_global = swing * gr[std::size_t(j)];
    int pj = ts.parent(std::size_t(j));
    glm::quat pg = pj >= 0 ? gr[std::size_t(pj)] : glm::quat(1, 0, 0, 0);
    pose.local_rotations[std::size_t(j)] = glm::normalize(glm::inverse(pg) * new_global);
  }
}

// Two-bone IK: turns joints a (hip) and b (knee) of `pose` so that the point c (the foot body
// point, carried by b's descendants) reaches `target`, keeping the chain's bend plane; the foot
// joint `f` keeps its global rotation (the sole stays as it was). gp/gr: scratch for FK.
// `forward`: the way a knee bends, for a straight leg (which has no bend plane of its own).
void two_bone_ik(Pose& pose, const Skeleton& ts, int a, int b, int f, const BodyJointSource& foot, glm::vec3 target,
                 glm::vec3 forward, std::vector<glm::vec3>& gp, std::vector<glm::quat>& gr) {
  forward_kinematics(gp, gr, ts, pose);
  const glm::vec3 pa = gp[std::size_t(a)], pb = gp[std::size_t(b)];
  const glm::vec3 pc = gp[std::size_t(foot.joint)] + gr[std::size_t(foot.joint)] * foot.local_offset;
  const glm::quat foot_global = gr[std::size_t(f)];
  const float lab = glm::length(pb - pa), lcb = glm::length(pc - pb);
  if (lab < 1e-5f || lcb < 1e-5f || glm::length(target - pa) < 1e-5f || glm::length(pc - pa) < 1e-5f) return;
  const float eps = 1e-4f * (lab + lcb);
  const float lat = std::clamp(glm::length(target - pa), eps, lab + lcb - eps);
  auto angle = [](glm::vec3 u, glm::vec3 v) { return std::acos(std::clamp(glm::dot(glm::normalize(u), glm::normalize(v)), -1.0f, 1.0f)); };
  const float ac_ab_0 = angle(pc - pa, pb - pa), ba_bc_0 = angle(pa - pb, pc - pb), ac_at_0 = angle(pc - pa, target - pa);
  const float ac_ab_1 = std::acos(std::clamp((lcb * lcb - lab * lab - lat * lat) / (-2.0f * lab * lat), -1.0f, 1.0f));
  const float ba_bc_1 = std::acos(std::clamp((lat * lat - lab * lab - lcb * lcb) / (-2.0f * lab * lcb), -1.0f, 1.0f));
  glm::vec3 axis0 = glm::cross(pc - pa, pb - pa);
  if (glm::length(axis0) < 1e-4f * lab * (lab + lcb)) axis0 = glm::cross(pc - pa, pb + forward * (0.1f * lab) - pa);  // straight: bend forward
  if (glm::length(axis0) < 1e-8f) return;
  axis0 = glm::normalize(axis0);
  glm::vec3 axis1 = glm::cross(pc - pa, target - pa);
  const glm::quat ga = gr[std::size_t(a)], gb = gr[std::size_t(b)];
  const glm::quat r0 = glm::angleAxis(ac_ab_1 - ac_ab_0, glm::inverse(ga) * axis0);
  const glm::quat r1 = glm::angleAxis(ba_bc_1 - ba_bc_0, glm::inverse(gb) * axis0);
  const glm::quat r2 = glm::length(axis1) > 1e-8f ? glm::angleAxis(ac_at_0, glm::inverse(ga) * glm::normalize(axis1)) : glm::quat(1, 0, 0, 0);
  auto& la = pose.local_rotations[std::size_t(a)];
  auto& lb = pose.local_rotations[std::size_t(b)];
  la = glm::normalize(la * (r0 * r2));
  lb = glm::normalize(lb * r1);
  if (f != b) {  // the foot keeps its global rotation
    forward_kinematics(gp, gr, ts, pose);
    const int fp = ts.parent(std::size_t(f));
    if (fp >= 0) pose.local_rotations[std::size_t(f)] = glm::normalize(glm::inverse(gr[std::size_t(fp)]) * foot_global);
  }
}

// Bones named for a chain's end but beside the chain (an IK-driven foot or hand, BodyMapping::
// followers) keep their rest placement relative to the chain's end: turned with the bone that
// carries the end (the shank, the forearm) and moved with the end point.
void move_followers(Pose& pose, const Retargeter& rt, const RestBody& rb, std::vector<glm::vec3>& gp, std::vector<glm::quat>& gr) {
  const Skeleton& ts = rt.target;
  const auto& m = rt.target_map;
  bool any = false;
  for (int f : m.followers) any = any || f >= 0;
  if (!any) return;
  forward_kinematics(gp, gr, ts, pose);
  const auto body = body_positions(m, gp, gr);
  for (auto [end, carrier] : {std::pair{J::left_foot, J::left_knee}, std::pair{J::right_foot, J::right_knee},
                              std::pair{J::left_hand, J::left_elbow}, std::pair{J::right_hand, J::right_elbow}}) {
    const int f = m.followers[std::size_t(end)], c = m.sources[std::size_t(carrier)].joint;
    if (f < 0 || c < 0 || f == c || ts.is_ancestor(f, c)) continue;
    const int p = ts.parent(std::size_t(f));
    const glm::quat delta = gr[std::size_t(c)] * glm::inverse(rb.gr[std::size_t(c)]);
    const glm::vec3 want_pos = at(body, end) + delta * (rb.gp[std::size_t(f)] - at(rb.body, end));
    const glm::quat want_rot = delta * rb.gr[std::size_t(f)];
    const glm::quat pg = p >= 0 ? gr[std::size_t(p)] : glm::quat(1, 0, 0, 0);
    const glm::vec3 pp = p >= 0 ? gp[std::size_t(p)] : glm::vec3(0.0f);
    pose.local_rotations[std::size_t(f)] = glm::normalize(glm::inverse(pg) * want_rot);
    pose.local_positions[std::size_t(f)] = glm::inverse(pg) * (want_pos - pp);
    forward_kinematics(gp, gr, ts, pose);  // the next follower may hang below this one
  }
}

// The hand's roll about its forearm beyond the forearm's own turn, from the rest pose (radians,
// right-handed about elbow->hand): the wrist's share of pronation. 0 when the hand body point is
// not a joint of its own.
float hand_roll(const BodyMapping& m, J elbow, J hand, std::span<const glm::quat> gr,
                std::span<const glm::vec3> gp0, std::span<const glm::quat> gr0) {
  const int e = m.sources[std::size_t(elbow)].joint, h = m.sources[std::size_t(hand)].joint;
  if (e < 0 || h < 0 || e == h) return 0.0f;
  const glm::vec3 axis0 = gp0[std::size_t(h)] + gr0[std::size_t(h)] * m.sources[std::size_t(hand)].local_offset -
                          (gp0[std::size_t(e)] + gr0[std::size_t(e)] * m.sources[std::size_t(elbow)].local_offset);
  if (glm::length(axis0) < 1e-6f) return 0.0f;
  const glm::quat fore = gr[std::size_t(e)] * glm::inverse(gr0[std::size_t(e)]);
  const glm::quat hnd = gr[std::size_t(h)] * glm::inverse(gr0[std::size_t(h)]);
  const glm::quat extra = glm::inverse(fore) * hnd;  // in the rest pose's frame
  const float along = glm::dot(glm::vec3(extra.x, extra.y, extra.z), glm::normalize(axis0));
  float angle = 2.0f * std::atan2(along, extra.w);
  if (angle > float(M_PI)) angle -= 2.0f * float(M_PI);
  if (angle < -float(M_PI)) angle += 2.0f * float(M_PI);
  return angle;
}

// Turns the target's hand joint about its forearm (elbow -> hand) by `roll` beyond the forearm.
void apply_hand_roll(Pose& pose, const Retargeter& rt, J elbow, J hand, float roll, std::vector<glm::vec3>& gp,
                     std::vector<glm::quat>& gr) {
  const auto& m = rt.target_map;
  const int e = m.sources[std::size_t(elbow)].joint, h = m.sources[std::size_t(hand)].joint;
  if (e < 0 || h < 0 || e == h || std::abs(roll) < 1e-5f) return;
  forward_kinematics(gp, gr, rt.target, pose);
  const glm::vec3 axis = gp[std::size_t(h)] + gr[std::size_t(h)] * m.sources[std::size_t(hand)].local_offset -
                         (gp[std::size_t(e)] + gr[std::size_t(e)] * m.sources[std::size_t(elbow)].local_offset);
  if (glm::length(axis) < 1e-6f) return;
  const int p = rt.target.parent(std::size_t(h));
  const glm::quat pg = p >= 0 ? gr[std::size_t(p)] : glm::quat(1, 0, 0, 0);
  const glm::quat g = glm::angleAxis(roll, glm::normalize(axis)) * gr[std::size_t(h)];
  pose.local_rotations[std::size_t(h)] = glm::normalize(glm::inverse(pg) * g);
}

bool joint_tracked(const BodyFrame& f, J j) {
  const glm::vec3& p = f[j];
  return f.conf(j) > 0.0f && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

}  // namespace

std::vector<ContactPhase> foot_contacts(std::span<const glm::vec3> foot, double fps) {
  std::vector<ContactPhase> out;
  const std::size_t n = foot.size();
  if (n < 3 || !(fps > 0)) return out;
  std::vector<float> heights;
  for (const auto& p : foot)
    if (std::isfinite(p.y)) heights.push_back(p.y);
  if (heights.empty()) return out;
  auto nth = heights.begin() + long(heights.size() / 20);
  std::nth_element(heights.begin(), nth, heights.end());
  const float floor_y = *nth;
  std::vector<char> on(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i > 0 ? i - 1 : i, hi = i + 1 < n ? i + 1 : i;
    const glm::vec3 d = foot[hi] - foot[lo];
    const float speed = std::sqrt(d.x * d.x + d.z * d.z) * float(fps) / float(std::max<std::size_t>(1, hi - lo));
    on[i] = std::isfinite(speed) && foot[i].y < floor_y + 0.06f && speed < 0.35f;
  }
  for (std::size_t i = 1; i + 1 < n; ++i)
    if (!on[i] && on[i - 1] && on[i + 1]) on[i] = 1;  // bridge a one-frame gap
  for (std::size_t i = 0; i < n;) {
    if (!on[i]) {
      ++i;
      continue;
    }
    std::size_t e = i;
    while (e < n && on[e]) ++e;
    if (e - i >= 3) out.push_back({i, e});
    i = e;
  }
  return out;
}

double foot_slide_cm(std::span<const glm::vec3> foot, std::span<const ContactPhase> phases) {
  if (phases.empty()) return 0.0;
  double sum = 0;
  for (const auto& ph : phases) {
    double d = 0;
    for (std::size_t i = ph.begin + 1; i < ph.end && i < foot.size(); ++i)
      d += std::hypot(double(foot[i].x - foot[i - 1].x), double(foot[i].z - foot[i - 1].z));
    sum += d;
  }
  return 100.0 * sum / double(phases.size());
}

namespace {
// Holds each foot of the retargeted clip where its contact phase began (the source's contacts;
// the floor position is pinned, the height follows the clip), released over kRelease frames.
void pin_feet(Clip& out, const Retargeter& rt, const std::array<std::vector<glm::vec3>, 2>& source_feet, double fps,
              std::vector<glm::vec3>& gp, std::vector<glm::quat>& gr) {
  constexpr std::size_t kRelease = 4;
  const Skeleton& ts = rt.target;
  const auto& m = rt.target_map.sources;
  const std::array<std::array<J, 3>, 2> legs = {{{J::left_hip, J::left_knee, J::left_foot}, {J::right_hip, J::right_knee, J::right_foot}}};
  for (std::size_t side = 0; side < 2; ++side) {
    const int a = m[std::size_t(legs[side][0])].joint, b = m[std::size_t(legs[side][1])].joint;
    const BodyJointSource foot = m[std::size_t(legs[side][2])];
    if (a < 0 || b < 0 || foot.joint < 0 || a == b || !ts.is_ancestor(a, b) || !ts.is_ancestor(b, foot.joint)) continue;
    // the joint whose rotation is the foot's: the knee's child on the way to the foot point
    int f = foot.joint;
    while (f >= 0 && ts.parent(std::size_t(f)) != b) f = ts.parent(std::size_t(f));
    if (f < 0) continue;
    auto foot_at = [&](const Pose& p) {
      forward_kinematics(gp, gr, ts, p);
      return gp[std::size_t(foot.joint)] + gr[std::size_t(foot.joint)] * foot.local_offset;
    };
    for (const auto& ph : foot_contacts(source_feet[side], fps)) {
      if (ph.begin >= out.frames()) break;
      const glm::vec3 pin = foot_at(out.pose(ph.begin));
      const std::size_t last = std::min(out.frames(), ph.end + kRelease);
      for (std::size_t i = ph.begin + 1; i < last; ++i) {
        Pose p = out.pose(i);
        const glm::vec3 natural = foot_at(p);
        // the character's forward this frame (a straight knee bends that way)
        const auto body = body_positions(rt.target_map, gp, gr);
        glm::vec3 right = at(body, J::right_hip) - at(body, J::left_hip);
        right.y = 0.0f;
        const glm::vec3 forward = glm::length(right) > 1e-6f ? glm::cross(glm::vec3(0, 1, 0), glm::normalize(right)) : glm::vec3(0, 0, 1);
        const float w = i < ph.end ? 1.0f : 1.0f - float(i - ph.end + 1) / float(kRelease + 1);
        const glm::vec3 want(glm::mix(natural.x, pin.x, w), natural.y, glm::mix(natural.z, pin.z, w));
        two_bone_ik(p, ts, a, b, f, foot, want, forward, gp, gr);
        out.set_pose(i, p);
      }
    }
  }
}

}  // namespace

double hinge_off_axis_deg(const Retargeter& rt, const Clip& clip) {
  const Skeleton& ts = rt.target;
  if (clip.skeleton.size() != ts.size() || clip.frames() == 0) return 0.0;
  const Pose rest = Pose::rest(ts);
  std::vector<glm::vec3> gp(ts.size());
  std::vector<glm::quat> gr(ts.size());
  forward_kinematics(gp, gr, ts, rest);
  const auto rb = body_positions(rt.target_map, gp, gr);
  glm::vec3 lateral = at(rb, J::right_hip) - at(rb, J::left_hip);
  lateral.y = 0.0f;
  if (glm::length(lateral) < 1e-6f) return 0.0;
  const glm::vec3 forward = glm::normalize(glm::cross(glm::vec3(0, 1, 0), glm::normalize(lateral)));
  double sum = 0;
  std::size_t n = 0;
  for (auto [top, hinge] : {std::pair{J::left_shoulder, J::left_elbow}, std::pair{J::right_shoulder, J::right_elbow},
                            std::pair{J::left_hip, J::left_knee}, std::pair{J::right_hip, J::right_knee}}) {
    const glm::vec3 above = at(rb, hinge) - at(rb, top);
    if (glm::length(above) < 1e-6f) continue;
    const glm::vec3 world_axis = glm::cross(glm::normalize(above), forward);
    if (glm::length(world_axis) < 0.3f) continue;  // the bone above points forward: no hinge to speak of
    const int j = rt.target_map.sources[std::size_t(hinge)].joint;
    if (j < 0) continue;
    const glm::vec3 h = glm::normalize(glm::inverse(gr[std::size_t(j)]) * world_axis);
    for (std::size_t f = 0; f < clip.frames(); ++f) {
      const glm::quat rel = glm::inverse(rest.local_rotations[std::size_t(j)]) * clip.pose(f).local_rotations[std::size_t(j)];
      const glm::vec3 v(rel.x, rel.y, rel.z);
      const double bend = 2.0 * std::atan2(double(glm::length(v)), std::abs(double(rel.w)));
      if (bend < 20.0 * M_PI / 180.0) continue;
      sum += std::acos(std::clamp(std::abs(double(glm::dot(glm::normalize(v), h))), 0.0, 1.0)) * 180.0 / M_PI;
      ++n;
    }
  }
  return n ? sum / double(n) : 0.0;
}

float body_hand_roll(const Skeleton& s, const BodyMapping& m, const Pose& pose, bool left) {
  std::vector<glm::vec3> gp(s.size()), gp0(s.size());
  std::vector<glm::quat> gr(s.size()), gr0(s.size());
  forward_kinematics(gp, gr, s, pose);
  forward_kinematics(gp0, gr0, s, Pose::rest(s));
  return left ? hand_roll(m, J::left_elbow, J::left_hand, gr, gp0, gr0) : hand_roll(m, J::right_elbow, J::right_hand, gr, gp0, gr0);
}

float body_heading(const std::array<glm::vec3, kBodyJoints>& b) {
  glm::vec3 right = (at(b, J::right_hip) - at(b, J::left_hip)) + (at(b, J::right_shoulder) - at(b, J::left_shoulder));
  right.y = 0.0f;
  if (glm::length(right) < 1e-6f) return 0.0f;
  glm::vec3 fwd = glm::cross(glm::vec3(0, 1, 0), glm::normalize(right));
  return std::atan2(fwd.x, fwd.z);
}

core::Result<Retargeter> retarget_prepare(const Skeleton& target) {
  auto m = body_map_auto(target);
  if (!m) return core::unexpected(m.error());
  Retargeter rt;
  rt.target = target;
  rt.target_map = *m;
  // the pelvis: the deepest common ancestor of both hips
  int l = m->sources[std::size_t(J::left_hip)].joint, r = m->sources[std::size_t(J::right_hip)].joint;
  for (int a = target.parent(std::size_t(l)); a >= 0; a = target.parent(std::size_t(a)))
    if (target.is_ancestor(a, r)) {
      rt.target_pelvis = a;
      break;
    }
  if (rt.target_pelvis < 0) rt.target_pelvis = 0;
  return rt;
}

core::Result<Clip> retarget_clip(const Retargeter& rt, const Clip& source_in, const RetargetOptions& o) {
  auto src_map = body_map_auto(source_in.skeleton);
  if (!src_map) return core::fail(core::ErrorCode::not_found, "{}: {}", source_in.name, src_map.error().message);
  const Clip source = o.fps > 0 ? clip_resample(source_in, o.fps) : source_in;
  const Skeleton& ts = rt.target;
  const std::size_t tn = ts.size();
  const RestBody rb = rest_body(rt);
  const float target_leg = rb.leg;

  std::vector<glm::vec3> sgp(source.skeleton.size());
  std::vector<glm::quat> sgr(source.skeleton.size());
  forward_kinematics(sgp, sgr, source.skeleton, source.pose(0));
  auto first = body_positions(*src_map, sgp, sgr);
  const float source_leg = leg_length(first);
  if (!(source_leg > 1e-4f) || !(target_leg > 1e-4f))
    return core::fail(core::ErrorCode::invalid_argument, "{}: cannot measure leg length for retargeting", source.name);
  const float scale = target_leg / source_leg;
  // re-base: source start (pelvis floor point, heading) -> character's origin and heading
  const glm::vec3 hip0 = 0.5f * (at(first, J::left_hip) + at(first, J::right_hip));
  const float yaw = o.heading_rad - body_heading(first);
  const glm::quat align = glm::angleAxis(yaw, glm::vec3(0, 1, 0));

  Clip out;
  out.name = source.name;
  out.skeleton = ts;
  out.fps = source.fps;
  out.resize(source.frames());
  std::vector<glm::vec3> gp(tn);
  std::vector<glm::quat> gr(tn);
  std::array<std::vector<glm::vec3>, 2> source_feet;  // left, right: where the source's feet are (for contacts)
  std::vector<glm::vec3> sgp0(source.skeleton.size());  // the source's rest pose, for the hands' roll
  std::vector<glm::quat> sgr0(source.skeleton.size());
  forward_kinematics(sgp0, sgr0, source.skeleton, Pose::rest(source.skeleton));
  for (std::size_t f = 0; f < source.frames(); ++f) {
    forward_kinematics(sgp, sgr, source.skeleton, source.pose(f));
    auto sb = body_positions(*src_map, sgp, sgr);
    source_feet[0].push_back(at(sb, J::left_foot));
    source_feet[1].push_back(at(sb, J::right_foot));
    for (auto& p : sb) p = align * p;  // into the character's heading
    // root motion: hip centre relative to the start, scaled by leg ratio, from the origin
    glm::vec3 hip = 0.5f * (at(sb, J::left_hip) + at(sb, J::right_hip));
    glm::vec3 rel = (hip - align * hip0) * scale;
    glm::vec3 pelvis_world(o.origin.x + rel.x, hip.y * scale + rb.pelvis_above_hips, o.origin.z + rel.z);
    Pose pose = rb.rest;
    pose_from_body(pose, rt, rb, sb, pelvis_world, nullptr, nullptr, gp, gr, o.hinge_twist);
    if (o.hand_roll)
      for (auto [e, h] : {std::pair{J::left_elbow, J::left_hand}, std::pair{J::right_elbow, J::right_hand}})
        apply_hand_roll(pose, rt, e, h, hand_roll(*src_map, e, h, sgr, sgp0, sgr0), gp, gr);
    out.set_pose(f, pose);
  }
  if (o.pin_feet) pin_feet(out, rt, source_feet, source.fps, gp, gr);
  if (std::any_of(rt.target_map.followers.begin(), rt.target_map.followers.end(), [](int j) { return j >= 0; }))
    for (std::size_t f = 0; f < out.frames(); ++f) {
      Pose p = out.pose(f);
      move_followers(p, rt, rb, gp, gr);
      out.set_pose(f, p);
    }
  return out;
}

core::Result<BodyPlacement> body_placement(const Retargeter& rt, const BodyFrame& body, glm::vec3 origin, float heading_rad) {
  for (J j : {J::left_hip, J::right_hip, J::left_knee, J::right_knee, J::left_foot, J::right_foot, J::neck})
    if (!joint_tracked(body, j))
      return core::fail(core::ErrorCode::invalid_argument, "body placement: the {} is not tracked", body_joint_name(j));
  const RestBody rb = rest_body(rt);
  const float body_leg = leg_length(body.positions);
  if (!(body_leg > 1e-4f) || !(rb.leg > 1e-4f))
    return core::fail(core::ErrorCode::invalid_argument, "body placement: cannot measure leg length");
  BodyPlacement p;
  p.align = glm::angleAxis(heading_rad - body_heading(body.positions), glm::vec3(0, 1, 0));
  p.hip_start = 0.5f * (body[J::left_hip] + body[J::right_hip]);
  p.floor_y = std::min(body[J::left_foot].y, body[J::right_foot].y);
  p.scale = rb.leg / body_leg;
  p.origin = origin;
  return p;
}

core::Result<Pose> retarget_body(const Retargeter& rt, const BodyFrame& body, const BodyPlacement& placement, const Pose* hold) {
  std::array<bool, kBodyJoints> tracked{};
  for (std::size_t j = 0; j < kBodyJoints; ++j) tracked[j] = joint_tracked(body, J(j));
  for (J j : {J::left_hip, J::right_hip, J::neck})
    if (!tracked[std::size_t(j)])
      return core::fail(core::ErrorCode::invalid_argument, "retarget body: the {} is not tracked", body_joint_name(j));
  const RestBody rb = rest_body(rt);
  if (hold && hold->size() != rt.target.size())
    return core::fail(core::ErrorCode::invalid_argument, "retarget body: the held pose has {} joints, the target {}", hold->size(),
                      rt.target.size());
  std::array<glm::vec3, kBodyJoints> sb = body.positions;
  for (std::size_t j = 0; j < kBodyJoints; ++j) sb[j] = tracked[j] ? placement.align * sb[j] : glm::vec3(0.0f);
  // the hip centre relative to the start, scaled, from the origin; its height over the body's
  // floor, scaled, over the character's rest feet
  const glm::vec3 hip = 0.5f * (body[J::left_hip] + body[J::right_hip]);
  const glm::vec3 rel = placement.align * (hip - placement.hip_start) * placement.scale;
  const float feet_rest = std::min(at(rb.body, J::left_foot).y, at(rb.body, J::right_foot).y);
  const glm::vec3 pelvis_world(placement.origin.x + rel.x, (hip.y - placement.floor_y) * placement.scale + feet_rest + rb.pelvis_above_hips,
                               placement.origin.z + rel.z);
  Pose pose = rb.rest;
  std::vector<glm::vec3> gp(rt.target.size());
  std::vector<glm::quat> gr(rt.target.size());
  pose_from_body(pose, rt, rb, sb, pelvis_world, &tracked, hold, gp, gr);
  move_followers(pose, rt, rb, gp, gr);
  return pose;
}

}  // namespace engine::anim
