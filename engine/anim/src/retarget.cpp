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
  const auto& tmap = rt.target_map;

  // target rest pose globals and its 15-joint body
  Pose rest = Pose::rest(ts);
  std::vector<glm::vec3> rgp(tn);
  std::vector<glm::quat> rgr(tn);
  forward_kinematics(rgp, rgr, ts, rest);
  auto target_body = body_positions(tmap, rgp, rgr);
  const glm::mat3 target_rest_frame = pelvis_frame(target_body);
  const float target_leg = leg_length(target_body);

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
  const glm::vec3 target_pelvis_rest = rgp[std::size_t(rt.target_pelvis)];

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
    Pose pose = rest;
    // pelvis orientation: the target's rest pelvis frame turned into the source's current one
    glm::mat3 rot = pelvis_frame(sb) * glm::transpose(target_rest_frame);
    glm::quat pelvis_global = glm::normalize(glm::quat_cast(rot)) * rgr[std::size_t(rt.target_pelvis)];
    int pp = ts.parent(std::size_t(rt.target_pelvis));
    glm::quat parent_global = pp >= 0 ? rgr[std::size_t(pp)] : glm::quat(1, 0, 0, 0);
    pose.local_rotations[std::size_t(rt.target_pelvis)] = glm::normalize(glm::inverse(parent_global) * pelvis_global);
    // root motion: hip centre relative to the start, scaled by leg ratio, from the origin
    glm::vec3 hip = 0.5f * (at(sb, J::left_hip) + at(sb, J::right_hip));
    glm::vec3 rel = (hip - align * hip0) * scale;
    glm::vec3 pelvis_world(o.origin.x + rel.x, hip.y * scale + (target_pelvis_rest.y - 0.5f * (at(target_body, J::left_hip).y + at(target_body, J::right_hip).y)),
                           o.origin.z + rel.z);
    glm::vec3 parent_pos = pp >= 0 ? rgp[std::size_t(pp)] : glm::vec3(0.0f);
    pose.local_positions[std::size_t(rt.target_pelvis)] = glm::inverse(parent_global) * (pelvis_world - parent_pos);
    // swing each bone, parents first, to the source's direction
    for (const Bone& b : kBones) {
      forward_kinematics(gp, gr, ts, pose);
      const auto& src_a = tmap.sources[std::size_t(b.from)];
      const auto& src_b = tmap.sources[std::size_t(b.to)];
      int j = src_a.joint;
      if (j < 0 || j == rt.target_pelvis) continue;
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
    out.set_pose(f, pose);
  }
  return out;
}

}  // namespace engine::anim
