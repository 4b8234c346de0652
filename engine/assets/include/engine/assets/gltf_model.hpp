#pragma once
// A glTF/GLB model for drawing: meshes (positions, normals, uvs, up to 4 joint weights per vertex
// in any component type, normalised or not, any byte stride), skins (joints, inverse bind
// matrices), the node hierarchy with full TRS (scale included), base-colour factors and textures
// (decoded to RGBA8), and animations as samplers that evaluate node TRS at any time.
// Everything is read through the one accessor reader; bad files are errors that name the file and
// the field.

#include <engine/anim/glm.hpp>
#include <engine/core/result.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace engine::assets {

struct ModelNode {
  std::string name;
  int parent = -1;            ///< parents precede children (the model's nodes are re-ordered so)
  glm::vec3 translation{0.0f};
  glm::quat rotation{1, 0, 0, 0};
  glm::vec3 scale{1.0f};
  int mesh = -1;
  int skin = -1;
};

struct ModelPrimitive {
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::vec2> uvs;
  std::vector<glm::u16vec4> joints;   ///< empty when not skinned
  std::vector<glm::vec4> weights;     ///< normalised to sum 1
  std::vector<std::uint32_t> indices;
  int material = -1;
};

struct ModelMesh {
  std::string name;
  std::vector<ModelPrimitive> primitives;
};

struct ModelSkin {
  std::vector<int> joints;                 ///< node indices
  std::vector<glm::mat4> inverse_bind;     ///< one per joint
};

struct ModelTexture {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  ///< width * height * 4
};

struct ModelMaterial {
  glm::vec4 base_color{1.0f};
  int texture = -1;  ///< into ModelData::textures
};

struct ModelChannel {
  int node = -1;
  enum class Path : std::uint8_t { translation, rotation, scale } path = Path::translation;
  enum class Interp : std::uint8_t { linear, step, cubic } interp = Interp::linear;
  std::vector<float> times;
  std::vector<float> values;  ///< 3 or 4 per key (x3 for cubic: in-tangent, value, out-tangent)
};

struct ModelAnimation {
  std::string name;
  float duration_s = 0.0f;
  std::vector<ModelChannel> channels;
};

struct ModelData {
  std::string name;
  std::vector<ModelNode> nodes;
  std::vector<ModelMesh> meshes;
  std::vector<ModelSkin> skins;
  std::vector<ModelMaterial> materials;
  std::vector<ModelTexture> textures;
  std::vector<ModelAnimation> animations;
};

core::Result<ModelData> gltf_load_model(const std::filesystem::path& path);
/// The same from glTF/GLB bytes (told apart by the GLB magic); `file_name` names them in errors.
/// External buffers and images are read from `base_dir`, relative paths inside it only; with an
/// empty base_dir no file is read.
core::Result<ModelData> gltf_parse_model(std::string_view bytes, const std::string& file_name,
                                         const std::filesystem::path& base_dir);

/// Node TRS of animation `animation` (or the rest pose when < 0) at time t_s (clamped).
std::vector<ModelNode> model_pose(const ModelData& model, int animation, float t_s);
/// Global matrices of every node (parents first).
std::vector<glm::mat4> model_node_globals(std::span<const ModelNode> nodes);
/// Joint palette of a skin: global(joint) * inverse_bind, appended to `out`.
void model_skin_palette(std::vector<glm::mat4>& out, const ModelData& model, int skin, std::span<const glm::mat4> globals);
/// Index of the animation with this name, or -1.
int model_find_animation(const ModelData& model, std::string_view name);

/// CPU skinning of one primitive (the reference the GPU path is tested against): world-space
/// positions, using node_global for unskinned meshes.
std::vector<glm::vec3> model_skin_positions(const ModelPrimitive& prim, std::span<const glm::mat4> palette,
                                            const glm::mat4& node_global);

/// World-space bounds of the model in a pose (for framing the camera).
void model_bounds(const ModelData& model, std::span<const glm::mat4> globals, glm::vec3& lo, glm::vec3& hi);

}  // namespace engine::assets
