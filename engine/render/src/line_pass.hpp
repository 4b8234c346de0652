#pragma once
// The line pass: debug lines (the ground grid, body skeletons) as a line list in world space,
// depth-tested against the meshes, one vertex buffer per frame slot that grows as needed.

#include "pass.hpp"
#include "pipeline.hpp"

#include <engine/render/renderer.hpp>

#include <span>

namespace engine::render {

class LinePass {
 public:
  LinePass(Device& device, VkRenderPass render_pass, VkDescriptorSetLayout scene_layout, std::uint32_t slots);

  void draw(std::span<const LineVertex> lines) { lines_.insert(lines_.end(), lines.begin(), lines.end()); }
  void clear() { lines_.clear(); }
  /// Copies the frame's vertices into the slot's buffer (grown first when too small).
  void prepare(const FrameContext& frame);
  void record(const FrameContext& frame) const;

 private:
  Device& device_;
  vk::Unique<VkPipelineLayout> layout_;
  vk::Unique<VkPipeline> pipeline_;
  std::vector<Buffer> vertices_;  // per frame slot
  std::vector<LineVertex> lines_;
};

}  // namespace engine::render
