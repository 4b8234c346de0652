// Headless rendering is a target like the window (Granite's headless platform, Vulkan-Samples'
// HeadlessWindow): each frame slot has its own colour and depth images, framebuffer and readback
// buffer, so frames in flight never share one. A slot follows the surface's size when it is next
// acquired (its fence has signalled, so nothing of it is in use): a resize needs no wait for the
// device, and read_pixels of an older frame still returns that frame at its own size.

#include "target.hpp"

#include <algorithm>
#include <cstring>
#include <vector>

namespace engine::render {

namespace {

class OffscreenTarget final : public RenderTarget {
 public:
  OffscreenTarget(Device& device, const platform::Surface& surface, std::uint32_t slots)
      : device_(device), surface_(surface), slots_(slots) {
    color_format_ = VK_FORMAT_R8G8B8A8_UNORM;
    render_pass_ = render_pass_create(device, color_format_, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    for (std::uint32_t s = 0; s < slots; ++s) slot_resize(slots_[s], surface_extent());
    current_ = 0;
  }

  VkExtent2D extent() const override { return slots_[current_].extent; }
  std::uint32_t image_count() const override { return std::uint32_t(slots_.size()); }

  core::Result<bool> acquire(std::uint32_t slot) override {
    current_ = slot;
    const VkExtent2D e = surface_extent();
    Slot& s = slots_[slot];
    if (e.width != s.extent.width || e.height != s.extent.height) slot_resize(s, e);
    return true;
  }

  VkFramebuffer framebuffer(std::uint32_t slot) const override { return slots_[slot].framebuffer; }

  void record_after_pass(VkCommandBuffer cmd, std::uint32_t slot) override {
    const Slot& s = slots_[slot];
    VkBufferImageCopy c{};
    c.bufferRowLength = 0;  // tightly packed rows: the readback's row pitch is width * 4
    c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    c.imageExtent = {s.extent.width, s.extent.height, 1};
    vkCmdCopyImageToBuffer(cmd, s.color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, s.readback.buffer, 1, &c);
    auto hb = vk::make<VkBufferMemoryBarrier>(VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER);
    hb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    hb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    hb.srcQueueFamilyIndex = hb.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    hb.buffer = s.readback.buffer;
    hb.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1, &hb, 0, nullptr);
  }

  core::Result<RgbaImage> read_pixels(std::uint32_t slot) const override {
    const Slot& s = slots_[slot];
    RgbaImage img;
    img.width = s.extent.width;
    img.height = s.extent.height;
    img.pixels.resize(std::size_t(img.width) * img.height * 4);
    std::memcpy(img.pixels.data(), s.readback.mapped, img.pixels.size());
    return img;
  }

 private:
  struct Slot {
    VkExtent2D extent{};
    Image color, depth;
    vk::Unique<VkFramebuffer> framebuffer;
    Buffer readback;
  };

  // a 0 x 0 surface still gets a 1 x 1 image: headless has nothing to wait for
  VkExtent2D surface_extent() const {
    auto e = surface_.extent();
    return {std::max(1u, e.width), std::max(1u, e.height)};
  }

  void slot_resize(Slot& s, VkExtent2D e) {
    s.framebuffer.reset();
    s.extent = e;
    s.color = image_create(device_, {e, color_format_, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                     VK_IMAGE_ASPECT_COLOR_BIT});
    s.depth = image_create(device_, {e, depth_format, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT});
    s.framebuffer = framebuffer_create(device_, render_pass_, s.color.view, s.depth.view, e);
    s.readback = buffer_create(device_, {VkDeviceSize(e.width) * e.height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryDomain::readback});
  }

  Device& device_;
  const platform::Surface& surface_;
  std::vector<Slot> slots_;
  std::uint32_t current_ = 0;
};

}  // namespace

std::unique_ptr<RenderTarget> offscreen_target_create(Device& device, const platform::Surface& surface, std::uint32_t slots) {
  return std::unique_ptr<RenderTarget>(new OffscreenTarget(device, surface, slots));
}

}  // namespace engine::render
