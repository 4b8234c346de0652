#pragma once
// Vulkan plumbing private to the renderer: one move-only RAII owner for every handle and checked
// calls (resources.hpp makes buffers and images; device.hpp the device they live on).

#include <engine/core/error.hpp>
#include <engine/core/log.hpp>

#include <vulkan/vulkan.h>

#include <fmt/core.h>

#include <cstring>
#include <utility>

namespace engine::render::vk {

const char* result_name(VkResult r);

/// For unrecoverable driver errors only (device lost, out of memory): logs and throws FatalError.
#define ENGINE_VK_CHECK(expr)                                                                     \
  do {                                                                                            \
    VkResult engine_vk_r_ = (expr);                                                               \
    if (engine_vk_r_ != VK_SUCCESS) ::engine::render::vk::check_failed(engine_vk_r_, #expr, __FILE__, __LINE__); \
  } while (0)
[[noreturn]] void check_failed(VkResult r, const char* expr, const char* file, int line);

/// Owns one device-level handle; destroyed with its vkDestroy* (or vkFree*) function.
template <typename T>
class Unique {
 public:
  using Destroy = void (*)(VkDevice, T, const VkAllocationCallbacks*);
  Unique() = default;
  Unique(VkDevice device, T handle, Destroy destroy) : device_(device), handle_(handle), destroy_(destroy) {}
  Unique(const Unique&) = delete;
  Unique& operator=(const Unique&) = delete;
  Unique(Unique&& o) noexcept
      : device_(std::exchange(o.device_, VK_NULL_HANDLE)), handle_(std::exchange(o.handle_, VK_NULL_HANDLE)),
        destroy_(std::exchange(o.destroy_, nullptr)) {}
  Unique& operator=(Unique&& o) noexcept {
    if (this != &o) {
      reset();
      device_ = std::exchange(o.device_, VK_NULL_HANDLE);
      handle_ = std::exchange(o.handle_, VK_NULL_HANDLE);
      destroy_ = std::exchange(o.destroy_, nullptr);
    }
    return *this;
  }
  ~Unique() { reset(); }
  void reset() {
    if (handle_ != VK_NULL_HANDLE && destroy_) destroy_(device_, handle_, nullptr);
    handle_ = VK_NULL_HANDLE;
  }
  T get() const { return handle_; }
  operator T() const { return handle_; }  // NOLINT: used as the raw handle in calls
  explicit operator bool() const { return handle_ != VK_NULL_HANDLE; }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  T handle_ = VK_NULL_HANDLE;
  Destroy destroy_ = nullptr;
};

template <typename T>
Unique<T> own(VkDevice device, T handle, void (*destroy)(VkDevice, T, const VkAllocationCallbacks*)) {
  return Unique<T>(device, handle, destroy);
}

/// A zeroed Vulkan struct with its sType set.
template <typename T>
T make(VkStructureType type) {
  T v{};
  v.sType = type;
  return v;
}

}  // namespace engine::render::vk
