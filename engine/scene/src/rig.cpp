#include <engine/scene/drawable.hpp>
#include <engine/scene/rig.hpp>

#include <engine/assets/motion_import.hpp>

namespace engine::scene {

core::Result<CharacterRig> rig_load(const std::filesystem::path& gltf) {
  CharacterRig rig;
  rig.name = gltf.string();
  ENGINE_TRY(model, assets::gltf_load_model(gltf));
  rig.model = std::move(model);
  ENGINE_TRY(skeleton, assets::gltf_load_skeleton(gltf));
  rig.skeleton = std::move(skeleton);
  // both list the nodes parents-first in the same depth-first order; a pose is written into the
  // nodes joint for node, so check that they agree rather than assume it
  const auto& nodes = rig.model.nodes;
  if (nodes.size() != rig.skeleton.size())
    return core::fail(core::ErrorCode::parse_error, "{}: {} model nodes but {} skeleton joints", rig.name, nodes.size(),
                      rig.skeleton.size());
  rig.parent_scale.assign(nodes.size(), glm::vec3(1.0f));
  std::vector<glm::vec3> accumulated(nodes.size(), glm::vec3(1.0f));
  for (std::size_t j = 0; j < nodes.size(); ++j) {
    if (nodes[j].parent != rig.skeleton.parent(j))
      return core::fail(core::ErrorCode::parse_error, "{}: node {} and skeleton joint {} have different parents", rig.name, j, j);
    const int p = nodes[j].parent;
    rig.parent_scale[j] = p >= 0 ? accumulated[std::size_t(p)] : glm::vec3(1.0f);
    accumulated[j] = rig.parent_scale[j] * nodes[j].scale;
  }
  auto rt = anim::retarget_prepare(rig.skeleton);
  if (!rt) return core::fail(rt.error().code, "{}: {}", rig.name, rt.error().message);
  rig.retargeter = std::move(*rt);
  rig.rest_height = rig_height(rig);
  return rig;
}

RigId rig_add(ecs::Registry& registry, CharacterRig rig) {
  auto* rigs = registry.ctx().find<SceneRigs>();
  if (!rigs) rigs = &registry.ctx().emplace<SceneRigs>();
  rigs->rigs.push_back(std::move(rig));
  return RigId(rigs->rigs.size() - 1);
}

CharacterRig& rig_get(ecs::Registry& registry, RigId id) {
  auto& rigs = registry.ctx().get<SceneRigs>().rigs;
  ENGINE_ASSERT(id < rigs.size(), "rig_get: no rig with that id");
  return rigs[id];
}

const CharacterRig& rig_get(const ecs::Registry& registry, RigId id) {
  const auto* rigs = registry.ctx().find<SceneRigs>();
  ENGINE_ASSERT(rigs && id < rigs->rigs.size(), "rig_get: no rig with that id");
  return rigs->rigs[id];
}

core::Result<const anim::Clip*> rig_clip(CharacterRig& rig, const std::string& name, const ClipSource& source) {
  auto it = rig.clips.find(name);
  if (it == rig.clips.end()) {
    if (!source) return core::fail(core::ErrorCode::invalid_argument, "clip '{}': no source to retarget", name);
    ENGINE_TRY(loaded, source());
    anim::RetargetOptions o;
    o.fps = 30.0;
    ENGINE_TRY(retargeted, anim::retarget_clip(rig.retargeter, loaded, o));
    it = rig.clips.emplace(name, std::move(retargeted)).first;
  }
  return &it->second;
}

float rig_height(const CharacterRig& rig) {
  glm::vec3 lo, hi;
  assets::model_bounds(rig.model, render::model_pose_matrices(rig.model, rig.model.nodes).node_globals, lo, hi);
  return hi.y > lo.y ? hi.y - lo.y : 0.0f;
}

std::array<glm::vec3, anim::kBodyJoints> rig_body(const CharacterRig& rig, const anim::Pose& pose) {
  std::vector<glm::vec3> gp(rig.skeleton.size());
  std::vector<glm::quat> gr(rig.skeleton.size());
  anim::forward_kinematics(gp, gr, rig.skeleton, pose);
  return anim::body_positions(rig.retargeter.target_map, gp, gr);
}

namespace {

// A skin's joints as its bind matrices place them: each joint's position in mesh space, and the
// skin index of its nearest ancestor that is a joint of the skin (-1: none).
struct SkinBind {
  std::vector<glm::vec3> at;
  std::vector<int> parent;
};
SkinBind skin_bind(const assets::ModelData& model, const assets::ModelSkin& skin) {
  SkinBind b;
  const std::size_t n = skin.joints.size();
  std::vector<int> index_of(model.nodes.size(), -1);  // node -> skin index
  for (std::size_t j = 0; j < n; ++j)
    if (skin.joints[j] >= 0 && std::size_t(skin.joints[j]) < model.nodes.size()) index_of[std::size_t(skin.joints[j])] = int(j);
  b.at.resize(n);
  b.parent.assign(n, -1);
  for (std::size_t j = 0; j < n; ++j) {
    b.at[j] = glm::vec3(glm::inverse(skin.inverse_bind[j])[3]);
    const int node = skin.joints[j];
    int up = node >= 0 && std::size_t(node) < model.nodes.size() ? model.nodes[std::size_t(node)].parent : -1;
    while (up >= 0 && index_of[std::size_t(up)] < 0) up = model.nodes[std::size_t(up)].parent;
    b.parent[j] = up >= 0 ? index_of[std::size_t(up)] : -1;
  }
  return b;
}

// The direction of skin joint k's bone in its own bind frame (the frame its inverse bind matrix
// maps to): to the mean of its child joints, or, for a joint without any, on from its parent
// joint to it. Zero where that is not a direction: no joint to go by, or children pointing away
// from each other (a pelvis with only its legs below it), whose mean is under a quarter of their
// mean distance.
glm::vec3 bone_direction(const assets::ModelSkin& skin, const SkinBind& bind, std::size_t k) {
  glm::vec3 sum(0.0f);
  float spread = 0.0f;
  int children = 0;
  for (std::size_t j = 0; j < bind.at.size(); ++j) {
    if (bind.parent[j] != int(k)) continue;
    const glm::vec3 d = bind.at[j] - bind.at[k];
    sum += d, spread += glm::length(d), ++children;
  }
  glm::vec3 dir = sum;
  if (children == 0) {
    if (bind.parent[k] < 0) return glm::vec3(0.0f);
    dir = bind.at[k] - bind.at[std::size_t(bind.parent[k])];
    spread = glm::length(dir);
  } else if (glm::length(sum) < 0.25f * spread) {
    return glm::vec3(0.0f);
  }
  const glm::vec3 local = glm::mat3(skin.inverse_bind[k]) * dir;
  const float len = glm::length(local);
  return len > 1e-6f && spread > 1e-6f ? local / len : glm::vec3(0.0f);
}

// Each skinned joint's palette matrix G x IBM becomes G x S x IBM, S scaling the joint's own bind
// frame by `girth` across its bone: the mesh skinned to it thickens about the bone's axis, its
// children's frames (and so the skeleton) untouched. (A bind matrix with a scale in it makes
// "across" slightly off perpendicular; rigs' bind matrices are rigid.)
void thicken_bones(const CharacterRig& rig, const std::vector<float>& girth, render::ModelPose& p) {
  const auto& model = rig.model;
  for (std::size_t s = 0; s < model.skins.size() && s < p.skin_offsets.size(); ++s) {
    const auto& skin = model.skins[s];
    const SkinBind bind = skin_bind(model, skin);
    for (std::size_t k = 0; k < skin.joints.size(); ++k) {
      const auto n = std::size_t(skin.joints[k]);
      if (n >= girth.size() || n >= p.node_globals.size() || girth[n] == 1.0f) continue;
      const glm::vec3 axis = bone_direction(skin, bind, k);
      if (axis == glm::vec3(0.0f)) continue;
      const glm::mat3 across = glm::mat3(1.0f) - glm::outerProduct(axis, axis);
      const glm::mat4 scale(glm::mat3(1.0f) + (girth[n] - 1.0f) * across);
      p.palette[p.skin_offsets[s] + k] = p.node_globals[n] * scale * skin.inverse_bind[k];
    }
  }
}

}  // namespace

render::ModelPose drawable_matrices(const CharacterRig& rig, const Drawable& d) {
  auto nodes = rig.model.nodes;
  if (d.posed)
    for (std::size_t j = 0; j < nodes.size() && j < d.pose.size(); ++j) {
      // the skeleton's offsets carry the ancestors' scale; the node's translation does not
      nodes[j].translation = d.pose.local_positions[j] / rig.parent_scale[j];
      nodes[j].rotation = d.pose.local_rotations[j];
    }
  for (std::size_t j = 0; j < nodes.size() && j < d.joint_scale.size(); ++j) nodes[j].scale *= d.joint_scale[j];
  render::ModelPose p;
  if (d.transform == glm::mat4(1.0f)) {
    p = render::model_pose_matrices(rig.model, nodes);
  } else {
    p.node_globals = assets::model_node_globals(nodes);
    for (auto& g : p.node_globals) g = d.transform * g;
    for (std::size_t s = 0; s < rig.model.skins.size(); ++s) {
      p.skin_offsets.push_back(std::uint32_t(p.palette.size()));
      assets::model_skin_palette(p.palette, rig.model, int(s), p.node_globals);
    }
  }
  if (!d.joint_girth.empty()) thicken_bones(rig, d.joint_girth, p);
  return p;
}

void drawable_bounds(const CharacterRig& rig, const render::ModelPose& matrices, glm::vec3& lo, glm::vec3& hi) {
  assets::model_bounds(rig.model, matrices.node_globals, lo, hi);
}

std::array<glm::vec3, anim::kBodyJoints> drawable_body(const CharacterRig& rig, const Drawable& d) {
  auto pose = d.posed ? d.pose : anim::Pose::rest(rig.skeleton);
  std::array<glm::vec3, anim::kBodyJoints> body;
  if (d.joint_scale.empty()) {
    body = rig_body(rig, pose);
  } else {
    // a joint's scale multiplies its children's offsets and its own points (the body's offsets
    // from their joints), and passes down: scale(j) = scale(parent) x joint_scale(j)
    const std::size_t n = rig.skeleton.size();
    std::vector<float> scale(n, 1.0f);
    for (std::size_t j = 0; j < n; ++j) {
      const int parent = rig.skeleton.parent(j);
      const float above = parent >= 0 ? scale[std::size_t(parent)] : 1.0f;
      scale[j] = above * (j < d.joint_scale.size() ? d.joint_scale[j] : 1.0f);
      if (j < pose.local_positions.size()) pose.local_positions[j] *= above;
    }
    std::vector<glm::vec3> gp(n);
    std::vector<glm::quat> gr(n);
    anim::forward_kinematics(gp, gr, rig.skeleton, pose);
    anim::BodyMapping scaled_map = rig.retargeter.target_map;
    for (auto& src : scaled_map.sources) src.local_offset *= scale[std::size_t(src.joint)];
    body = anim::body_positions(scaled_map, gp, gr);
  }
  for (auto& p : body) p = glm::vec3(d.transform * glm::vec4(p, 1.0f));
  return body;
}

}  // namespace engine::scene
