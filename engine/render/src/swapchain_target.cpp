// A window's swapchain as a render target. The swapchain is (re)made when the window's size no
// longer matches it, when acquire or present reports it out of date or suboptimal, and not at all
// while the window is minimised (0 x 0: acquire says there is nothing to draw into). The colour
// format is chosen once, so the render pass and the pipelines built against it outlive every
// remake; only images, views, framebuffers and the depth image are replaced.

#include "target.hpp"

#include <algorithm>
#include <vector>

namespace engine::render {

using core::ErrorCode;
using core::fail;

namespace {

class SwapchainTarget final : public RenderTarget {
 public:
  SwapchainTarget(Device& device, const platform::Surface& surface) : device_(device), surface_(surface) {}

  core::Status init(std::uint32_t slots) {
    std::uint32_t n = 0;
    vkGetPhysicalDeviceSurfaceFormatsKHR(device_.physical(), device_.surface(), &n, nullptr);
    std::vector<VkSurfaceFormatKHR> fmts(n);
    vkGetPhysicalDeviceSurfaceFormatsKHR(device_.physical(), device_.surface(), &n, fmts.data());
    if (fmts.empty()) return fail(ErrorCode::device_error, "the window surface reports no formats (an X server at 16-bit depth? use 24)");
    color_format_ = fmts[0].format;
    for (const auto& f : fmts)
      if (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) color_format_ = f.format;
    render_pass_ = render_pass_create(device_, color_format_, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR);
    for (std::uint32_t s = 0; s < slots; ++s) {
      auto sci = vk::make<VkSemaphoreCreateInfo>(VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO);
      VkSemaphore sem;
      ENGINE_VK_CHECK(vkCreateSemaphore(device_, &sci, nullptr, &sem));
      acquired_.push_back(vk::own(device_.get(), sem, vkDestroySemaphore));
    }
    return swapchain_create();
  }

  VkExtent2D extent() const override { return extent_; }
  std::uint32_t image_count() const override { return std::uint32_t(images_.size()); }

  core::Result<bool> acquire(std::uint32_t slot) override {
    auto e = surface_.extent();
    if (e.width == 0 || e.height == 0) return false;  // minimised
    if (!swapchain_ || e.width != extent_.width || e.height != extent_.height) ENGINE_TRY_STATUS(swapchain_create());
    if (!swapchain_) return false;
    VkResult r = vkAcquireNextImageKHR(device_, swapchain_, UINT64_MAX, acquired_[slot], VK_NULL_HANDLE, &image_index_);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) {
      ENGINE_TRY_STATUS(swapchain_create());
      return false;
    }
    if (r != VK_SUCCESS && r != VK_SUBOPTIMAL_KHR) return fail(ErrorCode::device_error, "vkAcquireNextImageKHR: {}", vk::result_name(r));
    return true;
  }

  VkFramebuffer framebuffer(std::uint32_t) const override { return framebuffers_[image_index_]; }

  TargetSync sync(std::uint32_t slot) const override {
    TargetSync s;
    s.wait = acquired_[slot];
    s.signal = rendered_[image_index_];
    return s;
  }

  core::Status present(std::uint32_t) override {
    auto pi = vk::make<VkPresentInfoKHR>(VK_STRUCTURE_TYPE_PRESENT_INFO_KHR);
    VkSemaphore rendered = rendered_[image_index_];
    pi.waitSemaphoreCount = 1;
    pi.pWaitSemaphores = &rendered;
    pi.swapchainCount = 1;
    VkSwapchainKHR sc = swapchain_;
    pi.pSwapchains = &sc;
    pi.pImageIndices = &image_index_;
    VkResult r = vkQueuePresentKHR(device_.queue(), &pi);
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) return swapchain_create();
    if (r != VK_SUCCESS) return fail(ErrorCode::device_error, "vkQueuePresentKHR: {}", vk::result_name(r));
    return {};
  }

  core::Result<RgbaImage> read_pixels(std::uint32_t) const override {
    return fail(ErrorCode::unsupported, "read_pixels: only headless renderers read back");
  }

 private:
  core::Status swapchain_create() {
    vkDeviceWaitIdle(device_);
    framebuffers_.clear();
    views_.clear();
    rendered_.clear();
    VkSurfaceCapabilitiesKHR caps;
    ENGINE_VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(device_.physical(), device_.surface(), &caps));
    auto e = surface_.extent();
    extent_ = caps.currentExtent.width != 0xffffffffu ? caps.currentExtent : VkExtent2D{e.width, e.height};
    if (extent_.width == 0 || extent_.height == 0) return {};  // minimised: wait
    auto si = vk::make<VkSwapchainCreateInfoKHR>(VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR);
    si.surface = device_.surface();
    si.minImageCount = std::max(caps.minImageCount, 2u);
    if (caps.maxImageCount) si.minImageCount = std::min(si.minImageCount, caps.maxImageCount);
    si.imageFormat = color_format_;
    si.imageColorSpace = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
    si.imageExtent = extent_;
    si.imageArrayLayers = 1;
    si.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
    si.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    si.preTransform = caps.currentTransform;
    si.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    si.presentMode = VK_PRESENT_MODE_FIFO_KHR;
    si.clipped = VK_TRUE;
    si.oldSwapchain = swapchain_.get();
    VkSwapchainKHR sc;
    VkResult r = vkCreateSwapchainKHR(device_, &si, nullptr, &sc);
    if (r != VK_SUCCESS) return fail(ErrorCode::device_error, "cannot create the swapchain: {}", vk::result_name(r));
    swapchain_ = vk::own(device_.get(), sc, vkDestroySwapchainKHR);
    std::uint32_t n = 0;
    vkGetSwapchainImagesKHR(device_, sc, &n, nullptr);
    images_.resize(n);
    vkGetSwapchainImagesKHR(device_, sc, &n, images_.data());
    depth_ = image_create(device_, {extent_, depth_format, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT});
    for (VkImage img : images_) {
      views_.push_back(image_view_create(device_, img, color_format_, VK_IMAGE_ASPECT_COLOR_BIT));
      framebuffers_.push_back(framebuffer_create(device_, render_pass_, views_.back(), depth_.view, extent_));
      auto sci = vk::make<VkSemaphoreCreateInfo>(VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO);
      VkSemaphore sem;
      ENGINE_VK_CHECK(vkCreateSemaphore(device_, &sci, nullptr, &sem));
      rendered_.push_back(vk::own(device_.get(), sem, vkDestroySemaphore));
    }
    return {};
  }

  Device& device_;
  const platform::Surface& surface_;
  VkExtent2D extent_{};
  vk::Unique<VkSwapchainKHR> swapchain_;
  std::vector<VkImage> images_;
  std::vector<vk::Unique<VkImageView>> views_;
  std::vector<vk::Unique<VkFramebuffer>> framebuffers_;
  std::vector<vk::Unique<VkSemaphore>> rendered_;  // per image: present waits on the one it rendered
  std::vector<vk::Unique<VkSemaphore>> acquired_;  // per frame slot
  Image depth_;
  std::uint32_t image_index_ = 0;
};

}  // namespace

core::Result<std::unique_ptr<RenderTarget>> swapchain_target_create(Device& device, const platform::Surface& surface,
                                                                    std::uint32_t slots) {
  auto t = std::make_unique<SwapchainTarget>(device, surface);
  ENGINE_TRY_STATUS(t->init(slots));
  return std::unique_ptr<RenderTarget>(std::move(t));
}

}  // namespace engine::render
