#include <engine/platform/surface.hpp>

#include <engine/core/log.hpp>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <cstdlib>
#include <mutex>

namespace engine::platform {
namespace {
std::string g_last_error;
void on_error(int code, const char* text) { g_last_error = fmt::format("GLFW error {:#x}: {}", code, text ? text : "?"); }
GLFWwindow* win(void* p) { return static_cast<GLFWwindow*>(p); }
int g_windows = 0;
}  // namespace

core::Result<std::unique_ptr<GlfwSurface>> GlfwSurface::create(std::uint32_t width, std::uint32_t height, const std::string& title) {
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((!display || !*display) && (!wayland || !*wayland))
    return core::fail(core::ErrorCode::device_error, "no display: DISPLAY is not set (run headless with --headless, or under xvfb-run)");
  glfwSetErrorCallback(on_error);
  if (g_windows == 0 && !glfwInit())
    return core::fail(core::ErrorCode::device_error, "cannot open a window: {}", g_last_error.empty() ? "glfwInit failed" : g_last_error);
  if (!glfwVulkanSupported()) {
    if (g_windows == 0) glfwTerminate();
    return core::fail(core::ErrorCode::device_error, "cannot open a window: GLFW finds no Vulkan loader");
  }
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
  GLFWwindow* w = glfwCreateWindow(int(width), int(height), title.c_str(), nullptr, nullptr);
  if (!w) {
    if (g_windows == 0) glfwTerminate();
    return core::fail(core::ErrorCode::device_error, "cannot open a window: {}", g_last_error);
  }
  ++g_windows;
  auto s = std::unique_ptr<GlfwSurface>(new GlfwSurface());
  s->window_ = w;
  return s;
}

GlfwSurface::~GlfwSurface() {
  if (window_) {
    glfwDestroyWindow(win(window_));
    if (--g_windows == 0) glfwTerminate();
  }
}

Extent GlfwSurface::extent() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(win(window_), &w, &h);
  return {std::uint32_t(std::max(w, 0)), std::uint32_t(std::max(h, 0))};
}

void GlfwSurface::poll_events() { glfwPollEvents(); }
bool GlfwSurface::should_close() const { return glfwWindowShouldClose(win(window_)) != 0; }
void GlfwSurface::request_close() { glfwSetWindowShouldClose(win(window_), GLFW_TRUE); }
void GlfwSurface::resize(std::uint32_t width, std::uint32_t height) { glfwSetWindowSize(win(window_), int(width), int(height)); }
bool GlfwSurface::key_down(int key) const { return glfwGetKey(win(window_), key) == GLFW_PRESS; }

std::vector<const char*> GlfwSurface::required_instance_extensions() const {
  std::uint32_t n = 0;
  const char** names = glfwGetRequiredInstanceExtensions(&n);
  return std::vector<const char*>(names, names + n);
}

VkResult GlfwSurface::create_vk_surface(VkInstance instance, VkSurfaceKHR* surface) const {
  return glfwCreateWindowSurface(instance, win(window_), nullptr, surface);
}

}  // namespace engine::platform
