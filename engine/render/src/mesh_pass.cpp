#include "mesh_pass.hpp"

#include <skinned_frag.h>
#include <skinned_vert.h>

#include <array>
#include <cstddef>

namespace engine::render {

MeshPass::MeshPass(Device& device, VkRenderPass render_pass, VkDescriptorSetLayout scene_layout) : device_(device) {
  VkDescriptorSetLayoutBinding mb{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  material_layout_ = descriptor_set_layout_create(device, std::span(&mb, 1));
  std::array<VkDescriptorSetLayout, 2> sets = {scene_layout, material_layout_.get()};
  layout_ = pipeline_layout_create(device, sets, sizeof(ScenePush), VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT);

  PipelineDesc pd;
  pd.vertex_spv = skinned_vert_spv;
  pd.fragment_spv = skinned_frag_spv;
  pd.vertex_stride = sizeof(GpuVertex);
  pd.attributes = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(GpuVertex, position)},
                   {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(GpuVertex, normal)},
                   {2, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(GpuVertex, uv)},
                   {3, 0, VK_FORMAT_R16G16B16A16_UINT, offsetof(GpuVertex, joints)},
                   {4, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(GpuVertex, weights)}};
  pd.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  pd.layout = layout_;
  pd.render_pass = render_pass;
  pipeline_ = pipeline_create(device, pd);

  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1024};
  auto dpi = vk::make<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
  dpi.maxSets = 1024;
  dpi.poolSizeCount = 1;
  dpi.pPoolSizes = &size;
  VkDescriptorPool dp;
  ENGINE_VK_CHECK(vkCreateDescriptorPool(device, &dpi, nullptr, &dp));
  material_pool_ = vk::own(device.get(), dp, vkDestroyDescriptorPool);

  sampler_ = sampler_create(device, {});
  assets::ModelTexture w;
  w.width = w.height = 1;
  w.rgba = {255, 255, 255, 255};
  white_ = texture_upload(device, w);
  white_set_ = texture_set(white_);
}

VkDescriptorSet MeshPass::texture_set(const Image& im) {
  auto ai = vk::make<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
  ai.descriptorPool = material_pool_;
  ai.descriptorSetCount = 1;
  VkDescriptorSetLayout l = material_layout_;
  ai.pSetLayouts = &l;
  VkDescriptorSet set;
  ENGINE_VK_CHECK(vkAllocateDescriptorSets(device_, &ai, &set));
  VkDescriptorImageInfo ii{sampler_, im.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  auto w = vk::make<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
  w.dstSet = set;
  w.dstBinding = 0;
  w.descriptorCount = 1;
  w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  w.pImageInfo = &ii;
  vkUpdateDescriptorSets(device_, 1, &w, 0, nullptr);
  return set;
}

ModelHandle MeshPass::upload(const assets::ModelData& model) {
  Model gm;
  for (const auto& mesh : model.meshes) {
    std::vector<Primitive> prims;
    for (const auto& p : mesh.primitives) {
      std::vector<GpuVertex> v(p.positions.size());
      for (std::size_t i = 0; i < v.size(); ++i) {
        v[i].position = p.positions[i];
        v[i].normal = p.normals[i];
        v[i].uv = p.uvs[i];
        v[i].joints = p.joints.empty() ? glm::u16vec4(0) : p.joints[i];
        v[i].weights = p.weights.empty() ? glm::vec4(1, 0, 0, 0) : p.weights[i];
      }
      Primitive gp;
      gp.vertices = buffer_upload(device_, std::as_bytes(std::span(v)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
      gp.indices = buffer_upload(device_, std::as_bytes(std::span(p.indices)), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
      gp.index_count = std::uint32_t(p.indices.size());
      gp.material = p.material;
      gp.skinned = !p.joints.empty();
      prims.push_back(std::move(gp));
    }
    gm.meshes.push_back(std::move(prims));
  }
  for (const auto& n : model.nodes) gm.nodes.push_back({n.mesh, n.skin});
  for (const auto& t : model.textures) {
    if (t.rgba.empty()) {
      gm.textures.emplace_back();
      gm.texture_sets.push_back(white_set_);
      continue;
    }
    gm.textures.push_back(texture_upload(device_, t));
    gm.texture_sets.push_back(texture_set(gm.textures.back()));
  }
  for (const auto& m : model.materials) {
    gm.material_colors.push_back(m.base_color);
    gm.material_texture.push_back(m.texture);
  }
  models_.push_back(std::move(gm));
  return ModelHandle{std::uint32_t(models_.size() - 1)};
}

void MeshPass::draw(ModelHandle model, const ModelPose& pose, const DrawOptions& options) {
  Draw d;
  d.model = model.id;
  d.palette_base = std::uint32_t(palette_.size());
  palette_.insert(palette_.end(), pose.palette.begin(), pose.palette.end());
  d.node_globals = pose.node_globals;
  d.skin_offsets = pose.skin_offsets;
  d.options = options;
  draws_.push_back(std::move(d));
}

void MeshPass::clear() {
  palette_.clear();
  draws_.clear();
}

void MeshPass::record(const FrameContext& frame) const {
  VkCommandBuffer cmd = frame.cmd;
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &frame.scene_set, 0, nullptr);
  for (const auto& d : draws_) {
    const Model& gm = models_[d.model];
    for (std::size_t n = 0; n < gm.nodes.size(); ++n) {
      const auto& node = gm.nodes[n];
      if (node.mesh < 0) continue;
      for (const auto& prim : gm.meshes[std::size_t(node.mesh)]) {
        ScenePush pc{};
        pc.model = d.node_globals[n];
        glm::vec4 color(1.0f);
        VkDescriptorSet tex = white_set_;
        bool has_tex = false;
        if (prim.material >= 0) {
          color = gm.material_colors[std::size_t(prim.material)];
          int t = gm.material_texture[std::size_t(prim.material)];
          if (t >= 0) tex = gm.texture_sets[std::size_t(t)], has_tex = true;
        }
        pc.base_color = d.options.override_color ? d.options.tint : color * d.options.tint;
        if (d.options.override_color || d.options.depth_parts) has_tex = false;
        pc.skinned = (prim.skinned && node.skin >= 0) ? 1u : 0u;
        pc.palette_offset = pc.skinned ? d.palette_base + d.skin_offsets[std::size_t(node.skin)] : 0u;
        pc.flags = (d.options.unlit ? 1u : 0u) | (d.options.depth_parts ? 2u : 0u);
        pc.has_texture = has_tex ? 1u : 0u;
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 1, 1, &tex, 0, nullptr);
        vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(pc), &pc);
        VkDeviceSize off = 0;
        VkBuffer vb = prim.vertices.buffer;
        vkCmdBindVertexBuffers(cmd, 0, 1, &vb, &off);
        vkCmdBindIndexBuffer(cmd, prim.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
        vkCmdDrawIndexed(cmd, prim.index_count, 1, 0, 0, 0);
      }
    }
  }
}

}  // namespace engine::render
