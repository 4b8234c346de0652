#pragma once
// A character rig: what every character drawn with one glTF file shares, loaded once. The model
// (meshes, skins, materials), its node skeleton, the retargeter onto that skeleton and the
// clips retargeted onto it so far, by name (the retarget cache). Rigs live in the world's
// context (SceneRigs) and components refer to them by RigId, so a rig has exactly one owner.

#include <engine/anim/retarget.hpp>
#include <engine/assets/gltf_model.hpp>
#include <engine/core/result.hpp>
#include <engine/ecs/registry.hpp>

#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace engine::scene {

using RigId = std::uint32_t;

struct CharacterRig {
  std::string name;              ///< the file it came from
  assets::ModelData model;
  anim::Skeleton skeleton;       ///< joint j is model node j (both parents-first, same order)
  anim::Retargeter retargeter;   ///< onto `skeleton`
  std::vector<glm::vec3> parent_scale;  ///< each node's ancestors' accumulated scale (skeleton offsets include it)
  std::map<std::string, anim::Clip, std::less<>> clips;  ///< retargeted so far, by name
  float rest_height = 0.0f;      ///< rig_height, measured once at load (metres)
};

/// Every rig of the world (registry ctx). A deque: adding a rig moves none, so a clip pointer
/// into a rig's cache stays valid.
struct SceneRigs {
  std::deque<CharacterRig> rigs;
};

/// The source of a clip to retarget (a motion index, a file), called once per rig and name.
using ClipSource = std::function<core::Result<anim::Clip>()>;

/// A glTF/GLB character: its model, skeleton and retargeter (an error names the file when it is
/// not a humanoid the body mapping knows, or its nodes and skeleton disagree).
core::Result<CharacterRig> rig_load(const std::filesystem::path& gltf);

/// Adds a rig to the world's SceneRigs; the id components use to refer to it.
RigId rig_add(ecs::Registry& registry, CharacterRig rig);
/// id must come from rig_add on this registry.
CharacterRig& rig_get(ecs::Registry& registry, RigId id);
const CharacterRig& rig_get(const ecs::Registry& registry, RigId id);

/// The clip `name` retargeted onto the rig (at 30 fps), retargeting source() on first use.
core::Result<const anim::Clip*> rig_clip(CharacterRig& rig, const std::string& name, const ClipSource& source);

/// Height of the rig's meshes in their rest pose (metres; 0 for a model without meshes): for
/// scaling a character of another size to the scene (Drawable::transform).
float rig_height(const CharacterRig& rig);

/// The 15-joint body of the rig in a pose (skeleton space, metres).
std::array<glm::vec3, anim::kBodyJoints> rig_body(const CharacterRig& rig, const anim::Pose& pose);

}  // namespace engine::scene
