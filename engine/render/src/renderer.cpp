// The frame loop over the renderer's parts: wait for a slot, let the target follow its surface
// and acquire, gather the draws in the passes, then record one render pass (meshes, lines, the
// overlay), the target's after-pass work, submit and present. Everything Vulkan is made in
// device.cpp, resources.cpp, pipeline.cpp, the targets and the passes.

#include "renderer_impl.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>

namespace engine::render {

using core::ErrorCode;
using core::fail;

void Renderer::Impl::frame_set_write(FrameSlot& s) {
  VkDescriptorBufferInfo scene{s.scene.buffer, 0, sizeof(SceneUbo)};
  VkDescriptorBufferInfo pal{s.palette.buffer, 0, VK_WHOLE_SIZE};
  std::array<VkWriteDescriptorSet, 2> w{};
  for (auto& x : w) x.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
  w[0].dstSet = s.set, w[0].dstBinding = 0, w[0].descriptorCount = 1, w[0].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
  w[0].pBufferInfo = &scene;
  w[1].dstSet = s.set, w[1].dstBinding = 1, w[1].descriptorCount = 1, w[1].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  w[1].pBufferInfo = &pal;
  vkUpdateDescriptorSets(*device, 2, w.data(), 0, nullptr);
}

namespace {

void frame_resources_create(Renderer::Impl& I) {
  Device& dev = *I.device;
  std::array<VkDescriptorSetLayoutBinding, 2> sb{};
  sb[0] = {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  sb[1] = {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr};
  I.scene_layout = descriptor_set_layout_create(dev, sb);

  const std::uint32_t n = std::uint32_t(I.slots.size());
  std::array<VkDescriptorPoolSize, 2> sizes = {VkDescriptorPoolSize{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, std::max(16u, n)},
                                               VkDescriptorPoolSize{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, std::max(16u, n)}};
  auto dpi = vk::make<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
  dpi.maxSets = std::max(16u, n);
  dpi.poolSizeCount = std::uint32_t(sizes.size());
  dpi.pPoolSizes = sizes.data();
  VkDescriptorPool dp;
  ENGINE_VK_CHECK(vkCreateDescriptorPool(dev, &dpi, nullptr, &dp));
  I.frame_pool = vk::own(dev.get(), dp, vkDestroyDescriptorPool);

  for (auto& s : I.slots) {
    auto ai = vk::make<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
    ai.commandPool = dev.command_pool();
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    ENGINE_VK_CHECK(vkAllocateCommandBuffers(dev, &ai, &s.cmd));
    auto fi = vk::make<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
    fi.flags = VK_FENCE_CREATE_SIGNALED_BIT;
    VkFence f;
    ENGINE_VK_CHECK(vkCreateFence(dev, &fi, nullptr, &f));
    s.fence = vk::own(dev.get(), f, vkDestroyFence);
    s.scene = buffer_create(dev, {sizeof(SceneUbo), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryDomain::upload});
    s.palette = buffer_create(dev, {64 * sizeof(glm::mat4), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, MemoryDomain::upload});
    auto dai = vk::make<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
    dai.descriptorPool = I.frame_pool;
    dai.descriptorSetCount = 1;
    VkDescriptorSetLayout l = I.scene_layout;
    dai.pSetLayouts = &l;
    ENGINE_VK_CHECK(vkAllocateDescriptorSets(dev, &dai, &s.set));
    I.frame_set_write(s);
  }
}

}  // namespace

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::~Renderer() = default;

core::Result<std::unique_ptr<Renderer>> Renderer::create(platform::Surface& surface, const RendererDesc& desc) {
  auto impl = std::make_unique<Impl>();
  impl->desc = desc;
  try {
    auto device = Device::create({desc.validation, desc.device_name}, surface);
    if (!device) return core::unexpected(device.error());
    impl->device = std::move(*device);
    const std::uint32_t slots = std::max<std::uint32_t>(1, desc.frames_in_flight);
    impl->slots.resize(slots);
    auto target = render_target_create(*impl->device, surface, slots);
    if (!target) return core::unexpected(target.error());
    impl->target = std::move(*target);
    frame_resources_create(*impl);
    impl->meshes = std::make_unique<MeshPass>(*impl->device, impl->target->render_pass(), impl->scene_layout);
    impl->lines = std::make_unique<LinePass>(*impl->device, impl->target->render_pass(), impl->scene_layout, slots);
  } catch (const core::FatalError& e) {
    return fail(ErrorCode::device_error, "Vulkan initialisation failed: {}", e.what());
  }
  return std::unique_ptr<Renderer>(new Renderer(std::move(impl)));
}

core::Result<ModelHandle> Renderer::upload_model(const assets::ModelData& model) { return impl_->meshes->upload(model); }

core::Result<bool> Renderer::begin_frame(const Camera& camera, const Light& light) {
  auto& I = *impl_;
  ENGINE_ASSERT(!I.in_frame, "begin_frame twice");
  const std::uint32_t slot = std::uint32_t(I.frame % I.slots.size());
  FrameSlot& s = I.slots[slot];
  auto t0 = std::chrono::steady_clock::now();
  VkFence f = s.fence;
  ENGINE_VK_CHECK(vkWaitForFences(*I.device, 1, &f, VK_TRUE, UINT64_MAX));
  I.stats.wait_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  s.garbage.clear();
  auto ready = I.target->acquire(slot);
  if (!ready) return core::unexpected(ready.error());
  if (!*ready) return false;
  I.scene_ubo.view_proj = camera.view_proj();
  I.scene_ubo.light_dir = glm::vec4(glm::normalize(light.direction), 0);
  I.scene_ubo.light_color = glm::vec4(light.color, 1);
  I.scene_ubo.ambient = glm::vec4(light.ambient, 1);
  I.meshes->clear();
  I.lines->clear();
  I.in_frame = true;
  return true;
}

void Renderer::draw_model(ModelHandle model, const ModelPose& pose, const DrawOptions& options) {
  auto& I = *impl_;
  ENGINE_ASSERT(I.in_frame && I.meshes->valid(model), "draw_model outside a frame or bad handle");
  I.meshes->draw(model, pose, options);
}

void Renderer::draw_lines(std::span<const LineVertex> lines) { impl_->lines->draw(lines); }

void Renderer::draw_grid(float half, float step, glm::vec3 c) {
  std::vector<LineVertex> v;
  int n = int(std::floor(half / step));
  for (int i = -n; i <= n; ++i) {
    glm::vec3 col = i == 0 ? glm::vec3(0.45f) : glm::vec3(0.28f);
    float o = float(i) * step;
    v.push_back({c + glm::vec3(o, 0, -half), col});
    v.push_back({c + glm::vec3(o, 0, half), col});
    v.push_back({c + glm::vec3(-half, 0, o), col});
    v.push_back({c + glm::vec3(half, 0, o), col});
  }
  draw_lines(v);
}

core::Status Renderer::end_frame() {
  auto& I = *impl_;
  ENGINE_ASSERT(I.in_frame, "end_frame without begin_frame");
  I.in_frame = false;
  const std::uint32_t slot = std::uint32_t(I.frame % I.slots.size());
  FrameSlot& s = I.slots[slot];
  auto t0 = std::chrono::steady_clock::now();
  FrameContext frame{s.cmd, slot, s.set, &s.garbage};

  // per-frame data into the slot's buffers
  const auto& palette = I.meshes->palette();
  if (buffer_grow(*I.device, s.palette, s.garbage, std::max<std::size_t>(1, palette.size()) * sizeof(glm::mat4),
                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, MemoryDomain::upload))
    I.frame_set_write(s);
  I.lines->prepare(frame);
  std::memcpy(s.scene.mapped, &I.scene_ubo, sizeof(SceneUbo));
  if (!palette.empty()) std::memcpy(s.palette.mapped, palette.data(), palette.size() * sizeof(glm::mat4));

  VkCommandBuffer cmd = s.cmd;
  ENGINE_VK_CHECK(vkResetCommandBuffer(cmd, 0));
  auto bi = vk::make<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  ENGINE_VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
  const VkExtent2D extent = I.target->extent();
  std::array<VkClearValue, 2> clear{};
  clear[0].color = {{I.desc.clear_color.r, I.desc.clear_color.g, I.desc.clear_color.b, 1.0f}};
  clear[1].depthStencil = {1.0f, 0};
  auto rp = vk::make<VkRenderPassBeginInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO);
  rp.renderPass = I.target->render_pass();
  rp.framebuffer = I.target->framebuffer(slot);
  rp.renderArea = {{0, 0}, extent};
  rp.clearValueCount = 2;
  rp.pClearValues = clear.data();
  vkCmdBeginRenderPass(cmd, &rp, VK_SUBPASS_CONTENTS_INLINE);
  VkViewport vp{0, 0, float(extent.width), float(extent.height), 0, 1};
  VkRect2D sc{{0, 0}, extent};
  vkCmdSetViewport(cmd, 0, 1, &vp);
  vkCmdSetScissor(cmd, 0, 1, &sc);
  I.meshes->record(frame);
  I.lines->record(frame);
  if (I.overlay) I.overlay->record(frame);
  vkCmdEndRenderPass(cmd);
  I.target->record_after_pass(cmd, slot);
  ENGINE_VK_CHECK(vkEndCommandBuffer(cmd));
  I.stats.record_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  VkFence f = s.fence;
  ENGINE_VK_CHECK(vkResetFences(*I.device, 1, &f));
  const TargetSync sync = I.target->sync(slot);
  auto si = vk::make<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
  if (sync.wait) {
    si.waitSemaphoreCount = 1;
    si.pWaitSemaphores = &sync.wait;
    si.pWaitDstStageMask = &sync.wait_stage;
  }
  if (sync.signal) {
    si.signalSemaphoreCount = 1;
    si.pSignalSemaphores = &sync.signal;
  }
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  ENGINE_VK_CHECK(vkQueueSubmit(I.device->queue(), 1, &si, f));
  I.last_submitted = int(slot);
  ENGINE_TRY_STATUS(I.target->present(slot));
  ++I.frame;
  ++I.stats.frames;
  return {};
}

core::Result<RgbaImage> Renderer::read_pixels() {
  auto& I = *impl_;
  if (I.device->surface()) return fail(ErrorCode::unsupported, "read_pixels: only headless renderers read back");
  if (I.last_submitted < 0) return fail(ErrorCode::invalid_argument, "read_pixels: no frame rendered yet");
  FrameSlot& s = I.slots[std::size_t(I.last_submitted)];
  VkFence f = s.fence;
  ENGINE_VK_CHECK(vkWaitForFences(*I.device, 1, &f, VK_TRUE, UINT64_MAX));
  return I.target->read_pixels(std::uint32_t(I.last_submitted));
}

std::string Renderer::device_name() const { return impl_->device->properties().deviceName; }
std::uint32_t Renderer::validation_messages() const { return impl_->device->validation_messages(); }
const FrameStats& Renderer::stats() const { return impl_->stats; }
platform::Extent Renderer::extent() const {
  const VkExtent2D e = impl_->target->extent();
  return {e.width, e.height};
}
Renderer::Impl& Renderer::internals() { return *impl_; }

}  // namespace engine::render
