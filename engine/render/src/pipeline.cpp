#include "pipeline.hpp"

#include <array>

namespace engine::render {

namespace {
vk::Unique<VkShaderModule> shader_create(Device& device, std::span<const std::uint32_t> code) {
  auto si = vk::make<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
  si.codeSize = code.size_bytes();
  si.pCode = code.data();
  VkShaderModule m;
  ENGINE_VK_CHECK(vkCreateShaderModule(device, &si, nullptr, &m));
  return vk::own(device.get(), m, vkDestroyShaderModule);
}
}  // namespace

vk::Unique<VkPipeline> pipeline_create(Device& device, const PipelineDesc& desc) {
  auto vm = shader_create(device, desc.vertex_spv), fm = shader_create(device, desc.fragment_spv);
  std::array<VkPipelineShaderStageCreateInfo, 2> stages{};
  for (auto& s : stages) s.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, s.pName = "main";
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT, stages[0].module = vm;
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT, stages[1].module = fm;
  VkVertexInputBindingDescription binding{0, desc.vertex_stride, VK_VERTEX_INPUT_RATE_VERTEX};
  auto vi = vk::make<VkPipelineVertexInputStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO);
  vi.vertexBindingDescriptionCount = 1;
  vi.pVertexBindingDescriptions = &binding;
  vi.vertexAttributeDescriptionCount = std::uint32_t(desc.attributes.size());
  vi.pVertexAttributeDescriptions = desc.attributes.data();
  auto ia = vk::make<VkPipelineInputAssemblyStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO);
  ia.topology = desc.topology;
  auto vp = vk::make<VkPipelineViewportStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO);
  vp.viewportCount = 1;
  vp.scissorCount = 1;
  auto rs = vk::make<VkPipelineRasterizationStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO);
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = desc.cull;
  rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  rs.lineWidth = 1.0f;
  auto ms = vk::make<VkPipelineMultisampleStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO);
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  auto ds = vk::make<VkPipelineDepthStencilStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO);
  ds.depthTestEnable = desc.depth_test ? VK_TRUE : VK_FALSE;
  ds.depthWriteEnable = desc.depth_write ? VK_TRUE : VK_FALSE;
  ds.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
  VkPipelineColorBlendAttachmentState cb{};
  cb.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  if (desc.alpha_blend) {
    cb.blendEnable = VK_TRUE;
    cb.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
    cb.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    cb.colorBlendOp = VK_BLEND_OP_ADD;
    cb.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    cb.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    cb.alphaBlendOp = VK_BLEND_OP_ADD;
  }
  auto cbs = vk::make<VkPipelineColorBlendStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO);
  cbs.attachmentCount = 1;
  cbs.pAttachments = &cb;
  std::array<VkDynamicState, 2> dyn = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  auto dy = vk::make<VkPipelineDynamicStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO);
  dy.dynamicStateCount = 2;
  dy.pDynamicStates = dyn.data();
  auto pi = vk::make<VkGraphicsPipelineCreateInfo>(VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO);
  pi.stageCount = 2;
  pi.pStages = stages.data();
  pi.pVertexInputState = &vi;
  pi.pInputAssemblyState = &ia;
  pi.pViewportState = &vp;
  pi.pRasterizationState = &rs;
  pi.pMultisampleState = &ms;
  pi.pDepthStencilState = &ds;
  pi.pColorBlendState = &cbs;
  pi.pDynamicState = &dy;
  pi.layout = desc.layout;
  pi.renderPass = desc.render_pass;
  VkPipeline p;
  ENGINE_VK_CHECK(vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &pi, nullptr, &p));
  return vk::own(device.get(), p, vkDestroyPipeline);
}

vk::Unique<VkPipelineLayout> pipeline_layout_create(Device& device, std::span<const VkDescriptorSetLayout> sets,
                                                    std::uint32_t push_bytes, VkShaderStageFlags push_stages) {
  VkPushConstantRange pc{push_stages, 0, push_bytes};
  auto pli = vk::make<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
  pli.setLayoutCount = std::uint32_t(sets.size());
  pli.pSetLayouts = sets.data();
  pli.pushConstantRangeCount = push_bytes > 0 ? 1 : 0;
  pli.pPushConstantRanges = push_bytes > 0 ? &pc : nullptr;
  VkPipelineLayout pl;
  ENGINE_VK_CHECK(vkCreatePipelineLayout(device, &pli, nullptr, &pl));
  return vk::own(device.get(), pl, vkDestroyPipelineLayout);
}

vk::Unique<VkDescriptorSetLayout> descriptor_set_layout_create(Device& device,
                                                               std::span<const VkDescriptorSetLayoutBinding> bindings) {
  auto li = vk::make<VkDescriptorSetLayoutCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
  li.bindingCount = std::uint32_t(bindings.size());
  li.pBindings = bindings.data();
  VkDescriptorSetLayout l;
  ENGINE_VK_CHECK(vkCreateDescriptorSetLayout(device, &li, nullptr, &l));
  return vk::own(device.get(), l, vkDestroyDescriptorSetLayout);
}

}  // namespace engine::render
