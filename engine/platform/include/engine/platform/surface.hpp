#pragma once
// Where frames go: a window (GLFW) or nothing at all (headless, rendering into offscreen images
// that are read back). Headless is a platform like any other, not a special case of the renderer.

#include <engine/core/result.hpp>

#include <vulkan/vulkan.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace engine::platform {

struct Extent {
  std::uint32_t width = 0, height = 0;
};

class Surface {
 public:
  virtual ~Surface() = default;
  virtual bool is_headless() const = 0;
  /// Current drawable size in pixels (0 x 0 while a window is minimised).
  virtual Extent extent() const = 0;
  virtual void poll_events() {}
  virtual bool should_close() const { return false; }
  /// Instance extensions the surface needs (none for headless).
  virtual std::vector<const char*> required_instance_extensions() const { return {}; }
  /// Creates the VkSurfaceKHR of a window; headless returns VK_ERROR_EXTENSION_NOT_PRESENT.
  virtual VkResult create_vk_surface(VkInstance, VkSurfaceKHR*) const { return VK_ERROR_EXTENSION_NOT_PRESENT; }
};

class HeadlessSurface final : public Surface {
 public:
  HeadlessSurface(std::uint32_t width, std::uint32_t height) : extent_{width, height} {}
  bool is_headless() const override { return true; }
  Extent extent() const override { return extent_; }
  void resize(std::uint32_t width, std::uint32_t height) { extent_ = {width, height}; }

 private:
  Extent extent_;
};

/// A GLFW window. With no display (no DISPLAY/WAYLAND_DISPLAY, or the server refuses), create
/// fails with one clear message; callers fall back to headless.
class GlfwSurface final : public Surface {
 public:
  static core::Result<std::unique_ptr<GlfwSurface>> create(std::uint32_t width, std::uint32_t height, const std::string& title);
  ~GlfwSurface() override;
  GlfwSurface(const GlfwSurface&) = delete;
  GlfwSurface& operator=(const GlfwSurface&) = delete;

  bool is_headless() const override { return false; }
  Extent extent() const override;
  void poll_events() override;
  bool should_close() const override;
  std::vector<const char*> required_instance_extensions() const override;
  VkResult create_vk_surface(VkInstance instance, VkSurfaceKHR* surface) const override;
  /// Key state by GLFW key code (e.g. 32 = space), for samples.
  bool key_down(int glfw_key) const;
  void request_close();
  /// Asks for a new client size in screen coordinates; extent() follows once the window system
  /// has applied it (at once under X without a window manager), and the renderer's next
  /// begin_frame remakes its swapchain at that size.
  void resize(std::uint32_t width, std::uint32_t height);
  /// The GLFWwindow*, for integrations that need it (the UI overlay); opaque here.
  void* native_handle() const { return window_; }

 private:
  GlfwSurface() = default;
  void* window_ = nullptr;  // GLFWwindow*; GLFW types stay out of public headers
};

}  // namespace engine::platform
