#pragma once
// The renderer's parts, private to engine/render (and its optional UI layer): the device, the
// target, the frame slots and the passes. renderer.cpp runs a frame through them.

#include "device.hpp"
#include "line_pass.hpp"
#include "mesh_pass.hpp"
#include "pass.hpp"
#include "target.hpp"

#include <engine/render/renderer.hpp>

#include <memory>
#include <utility>
#include <vector>

namespace engine::render {

struct alignas(16) SceneUbo {
  glm::mat4 view_proj;
  glm::vec4 light_dir, light_color, ambient;
};
static_assert(sizeof(SceneUbo) == 112, "mirrors the Scene block in shaders/*.vert");

/// One frame in flight: its command buffer and fence, and set 0 (the Scene block and the joint
/// palette) with the buffers behind it.
struct FrameSlot {
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  vk::Unique<VkFence> fence;
  Buffer scene, palette;
  VkDescriptorSet set = VK_NULL_HANDLE;
  std::vector<Buffer> garbage;  // freed once this slot's fence has signalled again
};

struct Renderer::Impl {
  std::unique_ptr<Device> device;  // first member: destroyed last
  RendererDesc desc;
  std::unique_ptr<RenderTarget> target;
  vk::Unique<VkDescriptorSetLayout> scene_layout;
  vk::Unique<VkDescriptorPool> frame_pool;
  std::unique_ptr<MeshPass> meshes;
  std::unique_ptr<LinePass> lines;
  Overlay* overlay = nullptr;  // not owned (UiLayer): detached here when the renderer goes first
  std::vector<FrameSlot> slots;

  // frame in progress
  std::uint64_t frame = 0;
  bool in_frame = false;
  int last_submitted = -1;
  SceneUbo scene_ubo{};
  FrameStats stats;

  ~Impl() {
    if (device) vkDeviceWaitIdle(*device);
    if (overlay) std::exchange(overlay, nullptr)->detach();
  }
  void frame_set_write(FrameSlot& s);
};

}  // namespace engine::render
