#pragma once
// The skinned-mesh pass: models uploaded once (vertex and index buffers, textures, materials),
// drawn each frame with GPU skinning from the frame's joint palette and a lit or flat material.

#include "pass.hpp"
#include "pipeline.hpp"

#include <engine/assets/gltf_model.hpp>
#include <engine/render/renderer.hpp>

#include <glm/glm.hpp>
#include <glm/gtc/type_precision.hpp>

namespace engine::render {

struct GpuVertex {
  glm::vec3 position;
  glm::vec3 normal;
  glm::vec2 uv;
  glm::u16vec4 joints;
  glm::vec4 weights;
};
static_assert(sizeof(GpuVertex) == 56);

struct alignas(16) ScenePush {
  glm::mat4 model;
  glm::vec4 base_color;
  std::uint32_t palette_offset, skinned, flags, has_texture;
};
static_assert(sizeof(ScenePush) == 96, "mirrors the push-constant block in shaders/skinned.*");

class MeshPass {
 public:
  MeshPass(Device& device, VkRenderPass render_pass, VkDescriptorSetLayout scene_layout);

  ModelHandle upload(const assets::ModelData& model);
  bool valid(ModelHandle model) const { return model.id < models_.size(); }
  /// Queues a draw; its palette is appended to the frame's palette (palette()).
  void draw(ModelHandle model, const ModelPose& pose, const DrawOptions& options);
  void clear();
  /// The frame's joint matrices, all draws concatenated (uploaded by the renderer into set 0).
  const std::vector<glm::mat4>& palette() const { return palette_; }
  void record(const FrameContext& frame) const;

 private:
  struct Primitive {
    Buffer vertices, indices;
    std::uint32_t index_count = 0;
    int material = -1;
    bool skinned = false;
  };
  struct Model {
    struct Node {
      int mesh = -1, skin = -1;
    };
    std::vector<std::vector<Primitive>> meshes;
    std::vector<Node> nodes;
    std::vector<glm::vec4> material_colors;
    std::vector<int> material_texture;          // index into textures, -1 none
    std::vector<Image> textures;
    std::vector<VkDescriptorSet> texture_sets;  // one per texture; the white set when it has no pixels
  };
  struct Draw {
    std::uint32_t model;
    std::uint32_t palette_base;
    std::vector<glm::mat4> node_globals;
    std::vector<std::uint32_t> skin_offsets;
    DrawOptions options;
  };

  VkDescriptorSet texture_set(const Image& image);

  Device& device_;
  vk::Unique<VkDescriptorSetLayout> material_layout_;
  vk::Unique<VkPipelineLayout> layout_;
  vk::Unique<VkPipeline> pipeline_;
  vk::Unique<VkDescriptorPool> material_pool_;
  vk::Unique<VkSampler> sampler_;
  Image white_;
  VkDescriptorSet white_set_ = VK_NULL_HANDLE;
  std::vector<Model> models_;
  std::vector<Draw> draws_;
  std::vector<glm::mat4> palette_;
};

}  // namespace engine::render
