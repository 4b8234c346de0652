#pragma once
// Graphics pipelines from a description: the shaders (SPIR-V compiled from shaders/ at build
// time), the vertex layout, the topology and the depth and blend state. Viewport and scissor are
// always dynamic, so a pipeline outlives a resize of its target.

#include "device.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace engine::render {

struct PipelineDesc {
  std::span<const std::uint32_t> vertex_spv;
  std::span<const std::uint32_t> fragment_spv;
  std::uint32_t vertex_stride = 0;  ///< bytes per vertex of binding 0
  std::vector<VkVertexInputAttributeDescription> attributes;
  VkPrimitiveTopology topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkCullModeFlags cull = VK_CULL_MODE_NONE;
  bool depth_test = true, depth_write = true;
  bool alpha_blend = false;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkRenderPass render_pass = VK_NULL_HANDLE;  ///< any pass compatible with the target's
};

vk::Unique<VkPipeline> pipeline_create(Device& device, const PipelineDesc& desc);

/// A pipeline layout of `sets` and, when `push_bytes` > 0, one push-constant range at offset 0.
vk::Unique<VkPipelineLayout> pipeline_layout_create(Device& device, std::span<const VkDescriptorSetLayout> sets,
                                                    std::uint32_t push_bytes, VkShaderStageFlags push_stages);
vk::Unique<VkDescriptorSetLayout> descriptor_set_layout_create(Device& device,
                                                               std::span<const VkDescriptorSetLayoutBinding> bindings);

}  // namespace engine::render
