#include "line_pass.hpp"

#include <lines_frag.h>
#include <lines_vert.h>

#include <algorithm>
#include <cstring>

namespace engine::render {

LinePass::LinePass(Device& device, VkRenderPass render_pass, VkDescriptorSetLayout scene_layout, std::uint32_t slots)
    : device_(device) {
  layout_ = pipeline_layout_create(device, std::span(&scene_layout, 1), 0, 0);
  PipelineDesc pd;
  pd.vertex_spv = lines_vert_spv;
  pd.fragment_spv = lines_frag_spv;
  pd.vertex_stride = sizeof(LineVertex);
  pd.attributes = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 12}};
  pd.topology = VK_PRIMITIVE_TOPOLOGY_LINE_LIST;
  pd.layout = layout_;
  pd.render_pass = render_pass;
  pipeline_ = pipeline_create(device, pd);
  for (std::uint32_t s = 0; s < slots; ++s)
    vertices_.push_back(buffer_create(device, {1024 * sizeof(LineVertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, MemoryDomain::upload}));
}

void LinePass::prepare(const FrameContext& frame) {
  Buffer& buf = vertices_[frame.slot];
  buffer_grow(device_, buf, *frame.garbage, std::max<std::size_t>(1, lines_.size()) * sizeof(LineVertex),
              VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, MemoryDomain::upload);
  if (!lines_.empty()) std::memcpy(buf.mapped, lines_.data(), lines_.size() * sizeof(LineVertex));
}

void LinePass::record(const FrameContext& frame) const {
  if (lines_.empty()) return;
  VkCommandBuffer cmd = frame.cmd;
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &frame.scene_set, 0, nullptr);
  VkDeviceSize off = 0;
  VkBuffer lb = vertices_[frame.slot].buffer;
  vkCmdBindVertexBuffers(cmd, 0, 1, &lb, &off);
  vkCmdDraw(cmd, std::uint32_t(lines_.size()), 1, 0, 0);
}

}  // namespace engine::render
