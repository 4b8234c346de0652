#pragma once
// The device and its queue: the instance (with the validation layer and a message counter when
// asked), the window's VkSurfaceKHR when there is a window (device choice must know which queue
// can present to it), the physical device picked by name or by type, the logical device, one
// graphics queue and its command pool. Everything else in the renderer is made on a Device.
//
// It reads no environment: RendererDesc (filled by the program, see renderer_desc_from_environment)
// says whether to validate and which device to take.

#include "vk.hpp"

#include <engine/core/result.hpp>
#include <engine/platform/surface.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

namespace engine::render {

struct DeviceDesc {
  bool validation = false;   ///< the Khronos validation layer; every warning or error counted
  std::string device_name;   ///< substring of the device's name (empty: discrete, integrated, else any)
};

class Device {
 public:
  /// Instance and device for drawing into `surface`: a window surface gets a VkSurfaceKHR and a
  /// queue that presents to it; a headless one needs no WSI at all.
  static core::Result<std::unique_ptr<Device>> create(const DeviceDesc& desc, const platform::Surface& surface);
  ~Device();
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical() const { return physical_; }
  VkDevice get() const { return device_; }
  operator VkDevice() const { return device_; }  // NOLINT: used as the raw handle in calls
  VkQueue queue() const { return queue_; }
  std::uint32_t queue_family() const { return queue_family_; }
  VkCommandPool command_pool() const { return pool_; }
  /// The window's surface; VK_NULL_HANDLE when headless.
  VkSurfaceKHR surface() const { return surface_; }
  const VkPhysicalDeviceProperties& properties() const { return props_; }
  const VkPhysicalDeviceMemoryProperties& memory_properties() const { return memory_; }
  std::uint32_t validation_messages() const { return validation_count_.load(); }

  /// Records `record(cmd)` into a fresh command buffer, submits it and waits for the queue:
  /// uploads at load time, never inside a frame.
  template <typename Fn>
  void one_shot(Fn&& record) {
    VkCommandBuffer cmd = one_shot_begin();
    record(cmd);
    one_shot_end(cmd);
  }

 private:
  Device() = default;
  core::Status init_instance(const DeviceDesc& desc, const platform::Surface& surface);
  core::Status init_device(const DeviceDesc& desc);
  VkCommandBuffer one_shot_begin();
  void one_shot_end(VkCommandBuffer cmd);

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  std::uint32_t queue_family_ = 0;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties props_{};
  VkPhysicalDeviceMemoryProperties memory_{};
  std::atomic<std::uint32_t> validation_count_{0};  // the debug callback's user data: Device stays put
};

}  // namespace engine::render
