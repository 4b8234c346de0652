#include "device.hpp"

#include <algorithm>
#include <cstring>
#include <vector>

namespace engine::render {

using core::ErrorCode;
using core::fail;

namespace {

VKAPI_ATTR VkBool32 VKAPI_CALL debug_callback(VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
                                              const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    static_cast<std::atomic<std::uint32_t>*>(user)->fetch_add(1);
    core::log_error("vulkan validation: {}", data && data->pMessage ? data->pMessage : "?");
  }
  return VK_FALSE;
}

}  // namespace

core::Result<std::unique_ptr<Device>> Device::create(const DeviceDesc& desc, const platform::Surface& surface) {
  auto d = std::unique_ptr<Device>(new Device());
  ENGINE_TRY_STATUS(d->init_instance(desc, surface));
  ENGINE_TRY_STATUS(d->init_device(desc));
  return d;
}

Device::~Device() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    if (pool_) vkDestroyCommandPool(device_, pool_, nullptr);
    vkDestroyDevice(device_, nullptr);
  }
  if (surface_) vkDestroySurfaceKHR(instance_, surface_, nullptr);
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
  }
  if (instance_) vkDestroyInstance(instance_, nullptr);
}

core::Status Device::init_instance(const DeviceDesc& desc, const platform::Surface& surface) {
  std::vector<const char*> exts = surface.required_instance_extensions();
  std::vector<const char*> layers;
  if (desc.validation) {
    std::uint32_t n = 0;
    vkEnumerateInstanceLayerProperties(&n, nullptr);
    std::vector<VkLayerProperties> avail(n);
    vkEnumerateInstanceLayerProperties(&n, avail.data());
    bool have = std::any_of(avail.begin(), avail.end(), [](const VkLayerProperties& l) {
      return std::strcmp(l.layerName, "VK_LAYER_KHRONOS_validation") == 0;
    });
    if (!have)
      return fail(ErrorCode::device_error, "validation requested but VK_LAYER_KHRONOS_validation is not installed "
                                           "(Debian package vulkan-validationlayers)");
    layers.push_back("VK_LAYER_KHRONOS_validation");
    exts.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  auto app = vk::make<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
  app.pApplicationName = "mosearch";
  app.pEngineName = "mosearch_engine";
  app.apiVersion = VK_API_VERSION_1_1;
  auto ci = vk::make<VkInstanceCreateInfo>(VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO);
  ci.pApplicationInfo = &app;
  ci.enabledExtensionCount = std::uint32_t(exts.size());
  ci.ppEnabledExtensionNames = exts.data();
  ci.enabledLayerCount = std::uint32_t(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  auto dbg = vk::make<VkDebugUtilsMessengerCreateInfoEXT>(VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT);
  dbg.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  dbg.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  dbg.pfnUserCallback = debug_callback;
  dbg.pUserData = &validation_count_;
  if (desc.validation) ci.pNext = &dbg;
  VkResult r = vkCreateInstance(&ci, nullptr, &instance_);
  if (r != VK_SUCCESS)
    return fail(ErrorCode::device_error, "cannot create a Vulkan instance ({}); install mesa-vulkan-drivers for lavapipe",
                vk::result_name(r));
  if (desc.validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (create) create(instance_, &dbg, nullptr, &messenger_);
  }
  if (!surface.is_headless()) {
    r = surface.create_vk_surface(instance_, &surface_);
    if (r != VK_SUCCESS) return fail(ErrorCode::device_error, "cannot create a window surface: {}", vk::result_name(r));
  }
  return {};
}

// Picks by name when asked (any other device is then refused), else by type: discrete over
// integrated over the rest (lavapipe). Only devices with a graphics queue that can present to the
// window (when there is one) count.
core::Status Device::init_device(const DeviceDesc& desc) {
  std::uint32_t n = 0;
  vkEnumeratePhysicalDevices(instance_, &n, nullptr);
  std::vector<VkPhysicalDevice> devices(n);
  vkEnumeratePhysicalDevices(instance_, &n, devices.data());
  if (devices.empty()) return fail(ErrorCode::device_error, "no Vulkan device (install mesa-vulkan-drivers for lavapipe)");
  const std::string& wanted = desc.device_name;
  int best = -1, best_rank = -1;
  std::string names;
  for (std::size_t i = 0; i < devices.size(); ++i) {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(devices[i], &p);
    names += (names.empty() ? "" : ", ") + std::string(p.deviceName);
    std::uint32_t qn = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(devices[i], &qn, nullptr);
    std::vector<VkQueueFamilyProperties> qs(qn);
    vkGetPhysicalDeviceQueueFamilyProperties(devices[i], &qn, qs.data());
    int family = -1;
    for (std::uint32_t q = 0; q < qn && family < 0; ++q) {
      if (!(qs[q].queueFlags & VK_QUEUE_GRAPHICS_BIT)) continue;
      VkBool32 present = VK_TRUE;
      if (surface_) vkGetPhysicalDeviceSurfaceSupportKHR(devices[i], q, surface_, &present);
      if (present) family = int(q);
    }
    if (family < 0) continue;
    int rank = p.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU ? 3 : p.deviceType == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU ? 2 : 1;
    if (!wanted.empty()) rank = std::string(p.deviceName).find(wanted) != std::string::npos ? 10 : -1;
    if (rank > best_rank) best_rank = rank, best = int(i), queue_family_ = std::uint32_t(family);
  }
  if (best < 0 || best_rank < 0)
    return fail(ErrorCode::device_error, "no usable Vulkan device{} (found: {})",
                wanted.empty() ? "" : " matching '" + wanted + "'", names.empty() ? "none" : names);
  physical_ = devices[std::size_t(best)];
  vkGetPhysicalDeviceProperties(physical_, &props_);
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
  float prio = 1.0f;
  auto qi = vk::make<VkDeviceQueueCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO);
  qi.queueFamilyIndex = queue_family_;
  qi.queueCount = 1;
  qi.pQueuePriorities = &prio;
  std::vector<const char*> exts;
  if (surface_) exts.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  auto di = vk::make<VkDeviceCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO);
  di.queueCreateInfoCount = 1;
  di.pQueueCreateInfos = &qi;
  di.enabledExtensionCount = std::uint32_t(exts.size());
  di.ppEnabledExtensionNames = exts.data();
  VkResult r = vkCreateDevice(physical_, &di, nullptr, &device_);
  if (r != VK_SUCCESS) return fail(ErrorCode::device_error, "cannot create the Vulkan device: {}", vk::result_name(r));
  vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
  auto pi = vk::make<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
  pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pi.queueFamilyIndex = queue_family_;
  ENGINE_VK_CHECK(vkCreateCommandPool(device_, &pi, nullptr, &pool_));
  return {};
}

VkCommandBuffer Device::one_shot_begin() {
  auto ai = vk::make<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
  ai.commandPool = pool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  VkCommandBuffer cmd;
  ENGINE_VK_CHECK(vkAllocateCommandBuffers(device_, &ai, &cmd));
  auto bi = vk::make<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  ENGINE_VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
  return cmd;
}

void Device::one_shot_end(VkCommandBuffer cmd) {
  ENGINE_VK_CHECK(vkEndCommandBuffer(cmd));
  auto si = vk::make<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  ENGINE_VK_CHECK(vkQueueSubmit(queue_, 1, &si, VK_NULL_HANDLE));
  ENGINE_VK_CHECK(vkQueueWaitIdle(queue_));
  vkFreeCommandBuffers(device_, pool_, 1, &cmd);
}

}  // namespace engine::render
