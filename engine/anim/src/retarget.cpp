#include <engine/anim/retarget.hpp>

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
                    std::vector<glm::vec3>& gp, std::vector<glm::quat>& gr) {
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
  for (const Bone& b : kBones) {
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
    glm::quat new_global = swing * gr[std::size_t(j)];
    int pj = ts.parent(std::size_t(j));
    glm::quat pg = pj >= 0 ? gr[std::size_t(pj)] : glm::quat(1, 0, 0, 0);
    pose.local_rotations[std::size_t(j)] = glm::normalize(glm::inverse(pg) * new_global);
  }
}

bool joint_tracked(const BodyFrame& f, J j) {
  const glm::vec3& p = f[j];
  return f.conf(j) > 0.0f && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

}  // namespace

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
  for (std::size_t f = 0; f < source.frames(); ++f) {
    forward_kinematics(sgp, sgr, source.skeleton, source.pose(f));
    auto sb = body_positions(*src_map, sgp, sgr);
    for (auto& p : sb) p = align * p;  // into the character's heading
    // root motion: hip centre relative to the start, scaled by leg ratio, from the origin
    glm::vec3 hip = 0.5f * (at(sb, J::left_hip) + at(sb, J::right_hip));
    glm::vec3 rel = (hip - align * hip0) * scale;
    glm::vec3 pelvis_world(o.origin.x + rel.x, hip.y * scale + rb.pelvis_above_hips, o.origin.z + rel.z);
    Pose pose = rb.rest;
    pose_from_body(pose, rt, rb, sb, pelvis_world, nullptr, nullptr, gp, gr);
    out.set_pose(f, pose);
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
  return pose;
}

}  // namespace engine::anim
