#pragma once
// Render targets: what a frame is drawn into. One interface, two kinds:
//   OffscreenTarget - headless: a colour + depth image per frame slot, copied after the pass into
//                     a host-cached buffer that read_pixels returns;
//   SwapchainTarget - a window: the swapchain's images, acquired before and presented after.
// The renderer does not know which it has. Each owns the render pass its framebuffers use (the
// colour attachment's final layout differs: TRANSFER_SRC for the copy, PRESENT_SRC for the
// window); pipelines are built against it. Both follow their surface's size: acquire() compares it
// with what the target holds and remakes what has the wrong size, so a resize between frames
// works on either.

#include "resources.hpp"

#include <engine/core/result.hpp>
#include <engine/platform/surface.hpp>
#include <engine/render/renderer.hpp>

#include <cstdint>
#include <memory>

namespace engine::render {

constexpr VkFormat depth_format = VK_FORMAT_D32_SFLOAT;

/// What end_frame's submission waits for and signals (both VK_NULL_HANDLE offscreen).
struct TargetSync {
  VkSemaphore wait = VK_NULL_HANDLE;
  VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  VkSemaphore signal = VK_NULL_HANDLE;
};

class RenderTarget {
 public:
  virtual ~RenderTarget() = default;
  RenderTarget() = default;
  RenderTarget(const RenderTarget&) = delete;
  RenderTarget& operator=(const RenderTarget&) = delete;

  /// The pass every draw of a frame is recorded in (colour clear + depth clear, one subpass).
  VkRenderPass render_pass() const { return render_pass_; }
  VkFormat color_format() const { return color_format_; }
  /// Size of the image the current (or last) frame draws into.
  virtual VkExtent2D extent() const = 0;
  /// Images the target cycles through (the UI backend sizes its buffers by it).
  virtual std::uint32_t image_count() const = 0;

  /// Makes frame slot `slot` ready to draw: follows the surface's size, then (a window) acquires
  /// an image. False when there is nothing to draw into (a minimised window). The slot's previous
  /// submission has finished (its fence was waited).
  virtual core::Result<bool> acquire(std::uint32_t slot) = 0;
  virtual VkFramebuffer framebuffer(std::uint32_t slot) const = 0;
  /// Commands after the render pass (offscreen: the copy into the readback buffer).
  virtual void record_after_pass(VkCommandBuffer, std::uint32_t /*slot*/) {}
  virtual TargetSync sync(std::uint32_t /*slot*/) const { return {}; }
  /// After the submission (a window: present).
  virtual core::Status present(std::uint32_t /*slot*/) { return {}; }
  /// The pixels of slot's last frame; its fence must have signalled. Unsupported for a window.
  virtual core::Result<RgbaImage> read_pixels(std::uint32_t slot) const = 0;

 protected:
  vk::Unique<VkRenderPass> render_pass_;
  VkFormat color_format_ = VK_FORMAT_R8G8B8A8_UNORM;
};

/// The target for `surface`: a swapchain when the device has a window surface, else offscreen.
core::Result<std::unique_ptr<RenderTarget>> render_target_create(Device& device, const platform::Surface& surface,
                                                                 std::uint32_t slots);

// Shared by both kinds.
vk::Unique<VkRenderPass> render_pass_create(Device& device, VkFormat color_format, VkImageLayout color_final_layout);
vk::Unique<VkFramebuffer> framebuffer_create(Device& device, VkRenderPass pass, VkImageView color, VkImageView depth,
                                             VkExtent2D extent);
/// Cannot fail but by a Vulkan error (thrown as FatalError, caught by Renderer::create).
std::unique_ptr<RenderTarget> offscreen_target_create(Device& device, const platform::Surface& surface, std::uint32_t slots);
core::Result<std::unique_ptr<RenderTarget>> swapchain_target_create(Device& device, const platform::Surface& surface,
                                                                    std::uint32_t slots);

}  // namespace engine::render
