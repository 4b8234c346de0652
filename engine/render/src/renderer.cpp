#include <engine/render/renderer.hpp>

#include "vk.hpp"

#include <engine/core/fs.hpp>

#include <skinned_vert.h>
#include <skinned_frag.h>
#include <lines_vert.h>
#include <lines_frag.h>

#include <stb_image_write.h>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <optional>

namespace engine::render {

using core::ErrorCode;
using core::fail;

namespace vk {
const char* result_name(VkResult r) {
  switch (r) {
    case VK_SUCCESS: return "VK_SUCCESS";
    case VK_NOT_READY: return "VK_NOT_READY";
    case VK_TIMEOUT: return "VK_TIMEOUT";
    case VK_ERROR_OUT_OF_HOST_MEMORY: return "VK_ERROR_OUT_OF_HOST_MEMORY";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY: return "VK_ERROR_OUT_OF_DEVICE_MEMORY";
    case VK_ERROR_INITIALIZATION_FAILED: return "VK_ERROR_INITIALIZATION_FAILED";
    case VK_ERROR_DEVICE_LOST: return "VK_ERROR_DEVICE_LOST";
    case VK_ERROR_LAYER_NOT_PRESENT: return "VK_ERROR_LAYER_NOT_PRESENT";
    case VK_ERROR_EXTENSION_NOT_PRESENT: return "VK_ERROR_EXTENSION_NOT_PRESENT";
    case VK_ERROR_INCOMPATIBLE_DRIVER: return "VK_ERROR_INCOMPATIBLE_DRIVER";
    case VK_ERROR_SURFACE_LOST_KHR: return "VK_ERROR_SURFACE_LOST_KHR";
    case VK_ERROR_OUT_OF_DATE_KHR: return "VK_ERROR_OUT_OF_DATE_KHR";
    case VK_SUBOPTIMAL_KHR: return "VK_SUBOPTIMAL_KHR";
    default: return "VkResult(other)";
  }
}
void check_failed(VkResult r, const char* expr, const char* file, int line) {
  std::string msg = fmt::format("{}:{}: {} failed: {}", file, line, expr, result_name(r));
  core::log_error("{}", msg);
  throw core::FatalError(msg);
}
}  // namespace vk

namespace {

struct GpuVertex {
  glm::vec3 position;
  glm::vec3 normal;
  glm::vec2 uv;
  glm::u16vec4 joints;
  glm::vec4 weights;
};
static_assert(sizeof(GpuVertex) == 56);

struct alignas(16) ScenePush {
  glm::mat4 model;
  glm::vec4 base_color;
  std::uint32_t palette_offset, skinned, flags, has_texture;
};
static_assert(sizeof(ScenePush) == 96, "mirrors the push-constant block in shaders/skinned.*");

struct alignas(16) SceneUbo {
  glm::mat4 view_proj;
  glm::vec4 light_dir, light_color, ambient;
};
static_assert(sizeof(SceneUbo) == 112, "mirrors the Scene block in shaders/*.vert");

template <typename T>
vk::Unique<T> own(VkDevice d, T h, void (*destroy)(VkDevice, T, const VkAllocationCallbacks*)) {
  return vk::Unique<T>(d, h, destroy);
}

VKAPI_ATTR VkBool32 VKAPI_CALL debug_callback(VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
                                              const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    static_cast<std::atomic<std::uint32_t>*>(user)->fetch_add(1);
    core::log_error("vulkan validation: {}", data && data->pMessage ? data->pMessage : "?");
  }
  return VK_FALSE;
}

// Declared first in Impl, destroyed last: the device and instance outlive every other object.
struct Core {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  Core() = default;
  Core(const Core&) = delete;
  Core& operator=(const Core&) = delete;
  ~Core() {
    if (device) vkDestroyDevice(device, nullptr);
    if (surface) vkDestroySurfaceKHR(instance, surface, nullptr);
    if (messenger) {
      auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
      if (destroy) destroy(instance, messenger, nullptr);
    }
    if (instance) vkDestroyInstance(instance, nullptr);
  }
};

struct GpuPrimitive {
  vk::Buffer vertices, indices;
  std::uint32_t index_count = 0;
  int material = -1;
  bool skinned = false;
};

struct GpuModel {
  struct Node {
    int mesh = -1, skin = -1;
  };
  std::vector<std::vector<GpuPrimitive>> meshes;
  std::vector<Node> nodes;
  std::vector<glm::vec4> material_colors;
  std::vector<int> material_texture;        // index into textures, -1 none
  std::vector<vk::Image> textures;
  std::vector<VkDescriptorSet> texture_sets;  // one per texture; white set used otherwise
};

struct DrawCall {
  std::uint32_t model;
  std::uint32_t palette_base;
  std::vector<glm::mat4> node_globals;
  std::vector<std::uint32_t> skin_offsets;
  DrawOptions options;
};

struct FrameSlot {
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  vk::Unique<VkFence> fence;
  vk::Unique<VkSemaphore> acquired;
  vk::Buffer scene, palette, lines;
  VkDescriptorSet set = VK_NULL_HANDLE;
  std::vector<vk::Buffer> garbage;  // freed once this slot's fence has signalled again
  // headless target
  vk::Image color, depth;
  vk::Unique<VkFramebuffer> framebuffer;
  vk::Buffer readback;
  bool submitted = false;
};

}  // namespace

struct Renderer::Impl {
  Core core;  // first member: destroyed last
  std::atomic<std::uint32_t> validation_count{0};
  platform::Surface* surface = nullptr;
  RendererDesc desc;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties props{};
  VkPhysicalDeviceMemoryProperties memory{};
  std::uint32_t queue_family = 0;
  VkQueue queue = VK_NULL_HANDLE;
  VkFormat color_format = VK_FORMAT_R8G8B8A8_UNORM;
  const VkFormat depth_format = VK_FORMAT_D32_SFLOAT;
  VkExtent2D extent{};

  vk::Unique<VkCommandPool> pool;
  vk::Unique<VkRenderPass> render_pass;
  vk::Unique<VkDescriptorSetLayout> scene_layout, material_layout;
  vk::Unique<VkPipelineLayout> mesh_layout, line_layout;
  vk::Unique<VkPipeline> mesh_pipeline, line_pipeline;
  vk::Unique<VkDescriptorPool> descriptor_pool;
  vk::Unique<VkSampler> sampler;
  vk::Image white;
  VkDescriptorSet white_set = VK_NULL_HANDLE;
  std::vector<GpuModel> models;
  std::vector<FrameSlot> slots;

  // swapchain target
  vk::Unique<VkSwapchainKHR> swapchain;
  std::vector<VkImage> swap_images;
  std::vector<vk::Unique<VkImageView>> swap_views;
  std::vector<vk::Unique<VkFramebuffer>> swap_framebuffers;
  std::vector<vk::Unique<VkSemaphore>> swap_rendered;
  vk::Image swap_depth;
  std::uint32_t swap_index = 0;

  // frame in progress
  std::uint64_t frame = 0;
  bool in_frame = false;
  int last_submitted = -1;
  SceneUbo scene_ubo{};
  std::vector<glm::mat4> palette;
  std::vector<LineVertex> lines;
  std::vector<DrawCall> draws;
  FrameStats stats;
  // UI overlay
  bool ui = false, ui_glfw = false, ui_frame = false;
  vk::Unique<VkDescriptorPool> ui_pool;

  ~Impl() {
    if (core.device) vkDeviceWaitIdle(core.device);
    if (ui) {
      ImGui_ImplVulkan_Shutdown();
      if (ui_glfw) ImGui_ImplGlfw_Shutdown();
      ImGui::DestroyContext();
    }
  }

  VkDevice dev() const { return core.device; }

  // ---- memory by intent ----
  std::uint32_t memory_type(std::uint32_t bits, vk::MemoryDomain domain) const {
    auto pick = [&](VkMemoryPropertyFlags want) -> int {
      for (std::uint32_t i = 0; i < memory.memoryTypeCount; ++i)
        if ((bits & (1u << i)) && (memory.memoryTypes[i].propertyFlags & want) == want) return int(i);
      return -1;
    };
    int t = -1;
    switch (domain) {
      case vk::MemoryDomain::device: t = pick(VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT); break;
      case vk::MemoryDomain::upload: t = pick(VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT); break;
      case vk::MemoryDomain::readback:
        t = pick(VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
        if (t < 0) t = pick(VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
        break;
    }
    if (t < 0) t = pick(0);
    if (t < 0) throw core::FatalError("no Vulkan memory type for a resource");
    return std::uint32_t(t);
  }

  vk::Unique<VkDeviceMemory> allocate(const VkMemoryRequirements& req, vk::MemoryDomain domain) {
    auto ai = vk::make<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
    ai.allocationSize = req.size;
    ai.memoryTypeIndex = memory_type(req.memoryTypeBits, domain);
    VkDeviceMemory mem;
    ENGINE_VK_CHECK(vkAllocateMemory(dev(), &ai, nullptr, &mem));
    return own(dev(), mem, vkFreeMemory);
  }

  vk::Buffer create_buffer(VkDeviceSize size, VkBufferUsageFlags usage, vk::MemoryDomain domain) {
    vk::Buffer b;
    auto bi = vk::make<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
    bi.size = std::max<VkDeviceSize>(size, 16);
    bi.usage = usage;
    bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VkBuffer buf;
    ENGINE_VK_CHECK(vkCreateBuffer(dev(), &bi, nullptr, &buf));
    b.buffer = own(dev(), buf, vkDestroyBuffer);
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(dev(), buf, &req);
    b.memory = allocate(req, domain);
    ENGINE_VK_CHECK(vkBindBufferMemory(dev(), buf, b.memory, 0));
    b.size = bi.size;
    if (domain != vk::MemoryDomain::device) ENGINE_VK_CHECK(vkMapMemory(dev(), b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped));
    return b;
  }

  vk::Unique<VkImageView> image_view(VkImage image, VkFormat format, VkImageAspectFlags aspect) {
    auto vi = vk::make<VkImageViewCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO);
    vi.image = image;
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = format;
    vi.subresourceRange = {aspect, 0, 1, 0, 1};
    VkImageView view;
    ENGINE_VK_CHECK(vkCreateImageView(dev(), &vi, nullptr, &view));
    return own(dev(), view, vkDestroyImageView);
  }

  vk::Image create_image(VkExtent2D ext, VkFormat format, VkImageUsageFlags usage, VkImageAspectFlags aspect) {
    vk::Image im;
    auto ii = vk::make<VkImageCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO);
    ii.imageType = VK_IMAGE_TYPE_2D;
    ii.format = format;
    ii.extent = {ext.width, ext.height, 1};
    ii.mipLevels = 1;
    ii.arrayLayers = 1;
    ii.samples = VK_SAMPLE_COUNT_1_BIT;
    ii.tiling = VK_IMAGE_TILING_OPTIMAL;
    ii.usage = usage;
    ii.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    VkImage img;
    ENGINE_VK_CHECK(vkCreateImage(dev(), &ii, nullptr, &img));
    im.image = own(dev(), img, vkDestroyImage);
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(dev(), img, &req);
    im.memory = allocate(req, vk::MemoryDomain::device);
    ENGINE_VK_CHECK(vkBindImageMemory(dev(), img, im.memory, 0));
    im.view = image_view(img, format, aspect);
    im.format = format;
    im.extent = ext;
    return im;
  }

  template <typename Fn>
  void one_shot(Fn&& record) {
    auto ai = vk::make<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
    ai.commandPool = pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VkCommandBuffer cmd;
    ENGINE_VK_CHECK(vkAllocateCommandBuffers(dev(), &ai, &cmd));
    auto bi = vk::make<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    ENGINE_VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
    record(cmd);
    ENGINE_VK_CHECK(vkEndCommandBuffer(cmd));
    auto si = vk::make<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    ENGINE_VK_CHECK(vkQueueSubmit(queue, 1, &si, VK_NULL_HANDLE));
    ENGINE_VK_CHECK(vkQueueWaitIdle(queue));
    vkFreeCommandBuffers(dev(), pool, 1, &cmd);
  }

  vk::Buffer device_buffer(const void* data, VkDeviceSize size, VkBufferUsageFlags usage) {
    vk::Buffer staging = create_buffer(size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, vk::MemoryDomain::upload);
    std::memcpy(staging.mapped, data, size);
    vk::Buffer b = create_buffer(size, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryDomain::device);
    one_shot([&](VkCommandBuffer cmd) {
      VkBufferCopy c{0, 0, size};
      vkCmdCopyBuffer(cmd, staging.buffer, b.buffer, 1, &c);
    });
    return b;
  }

  static void barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to, VkAccessFlags src_access,
                      VkAccessFlags dst_access, VkPipelineStageFlags src_stage, VkPipelineStageFlags dst_stage) {
    auto b = vk::make<VkImageMemoryBarrier>(VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER);
    b.oldLayout = from;
    b.newLayout = to;
    b.srcAccessMask = src_access;
    b.dstAccessMask = dst_access;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 0, nullptr, 0, nullptr, 1, &b);
  }

  vk::Image texture(const assets::ModelTexture& t) {
    VkExtent2D ext{std::uint32_t(t.width), std::uint32_t(t.height)};
    vk::Image im = create_image(ext, VK_FORMAT_R8G8B8A8_UNORM, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                VK_IMAGE_ASPECT_COLOR_BIT);
    vk::Buffer staging = create_buffer(t.rgba.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, vk::MemoryDomain::upload);
    std::memcpy(staging.mapped, t.rgba.data(), t.rgba.size());
    one_shot([&](VkCommandBuffer cmd) {
      barrier(cmd, im.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0, VK_ACCESS_TRANSFER_WRITE_BIT,
              VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
      VkBufferImageCopy c{};
      c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      c.imageExtent = {ext.width, ext.height, 1};
      vkCmdCopyBufferToImage(cmd, staging.buffer, im.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &c);
      barrier(cmd, im.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
              VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
              VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT);
    });
    return im;
  }

  VkDescriptorSet texture_set(const vk::Image& im) {
    auto ai = vk::make<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
    ai.descriptorPool = descriptor_pool;
    ai.descriptorSetCount = 1;
    VkDescriptorSetLayout l = material_layout;
    ai.pSetLayouts = &l;
    VkDescriptorSet set;
    ENGINE_VK_CHECK(vkAllocateDescriptorSets(dev(), &ai, &set));
    VkDescriptorImageInfo ii{sampler, im.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    auto w = vk::make<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
    w.dstSet = set;
    w.dstBinding = 0;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    w.pImageInfo = &ii;
    vkUpdateDescriptorSets(dev(), 1, &w, 0, nullptr);
    return set;
  }

  void write_frame_set(FrameSlot& s) {
    VkDescriptorBufferInfo scene{s.scene.buffer, 0, sizeof(SceneUbo)};
    VkDescriptorBufferInfo pal{s.palette.buffer, 0, VK_WHOLE_SIZE};
    std::array<VkWriteDescriptorSet, 2> w{};
    for (auto& x : w) x.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    w[0].dstSet = s.set, w[0].dstBinding = 0, w[0].descriptorCount = 1, w[0].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    w[0].pBufferInfo = &scene;
    w[1].dstSet = s.set, w[1].dstBinding = 1, w[1].descriptorCount = 1, w[1].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    w[1].pBufferInfo = &pal;
    vkUpdateDescriptorSets(dev(), 2, w.data(), 0, nullptr);
  }

  core::Status init_instance() {
    std::vector<const char*> exts = surface->required_instance_extensions();
    std::vector<const char*> layers;
    const char* env_val = std::getenv("ENGINE_VK_VALIDATION");
    bool validation = desc.validation || (env_val && std::string(env_val) == "1");
    if (validation) {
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
    dbg.pUserData = &validation_count;
    if (validation) ci.pNext = &dbg;
    VkResult r = vkCreateInstance(&ci, nullptr, &core.instance);
    if (r != VK_SUCCESS)
      return fail(ErrorCode::device_error, "cannot create a Vulkan instance ({}); install mesa-vulkan-drivers for lavapipe",
                  vk::result_name(r));
    if (validation) {
      auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(core.instance, "vkCreateDebugUtilsMessengerEXT"));
      if (create) create(core.instance, &dbg, nullptr, &core.messenger);
    }
    if (!surface->is_headless()) {
      r = surface->create_vk_surface(core.instance, &core.surface);
      if (r != VK_SUCCESS) return fail(ErrorCode::device_error, "cannot create a window surface: {}", vk::result_name(r));
    }
    return {};
  }

  core::Status init_device() {
    std::uint32_t n = 0;
    vkEnumeratePhysicalDevices(core.instance, &n, nullptr);
    std::vector<VkPhysicalDevice> devices(n);
    vkEnumeratePhysicalDevices(core.instance, &n, devices.data());
    if (devices.empty()) return fail(ErrorCode::device_error, "no Vulkan device (install mesa-vulkan-drivers for lavapipe)");
    std::string wanted = desc.device_name;
    if (const char* env = std::getenv("ENGINE_VK_DEVICE"); env && *env) wanted = env;
    int best = -1, best_rank = -1;
    std::string names;
    for (std::size_t i = 0; i < devices.size(); ++i) {
      VkPhysicalDeviceProperties p;
      vkGetPhysicalDeviceProperties(devices[i], &p);
      names += (names.empty() ? "" : ", ") + std::string(p.deviceName);
      // a graphics queue that can also present to the window
      std::uint32_t qn = 0;
      vkGetPhysicalDeviceQueueFamilyProperties(devices[i], &qn, nullptr);
      std::vector<VkQueueFamilyProperties> qs(qn);
      vkGetPhysicalDeviceQueueFamilyProperties(devices[i], &qn, qs.data());
      int family = -1;
      for (std::uint32_t q = 0; q < qn && family < 0; ++q) {
        if (!(qs[q].queueFlags & VK_QUEUE_GRAPHICS_BIT)) continue;
        VkBool32 present = VK_TRUE;
        if (core.surface) vkGetPhysicalDeviceSurfaceSupportKHR(devices[i], q, core.surface, &present);
        if (present) family = int(q);
      }
      if (family < 0) continue;
      int rank = p.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU ? 3 : p.deviceType == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU ? 2 : 1;
      if (!wanted.empty()) rank = std::string(p.deviceName).find(wanted) != std::string::npos ? 10 : -1;
      if (rank > best_rank) best_rank = rank, best = int(i), queue_family = std::uint32_t(family);
    }
    if (best < 0 || best_rank < 0)
      return fail(ErrorCode::device_error, "no usable Vulkan device{} (found: {})",
                  wanted.empty() ? "" : " matching '" + wanted + "'", names.empty() ? "none" : names);
    physical = devices[std::size_t(best)];
    vkGetPhysicalDeviceProperties(physical, &props);
    vkGetPhysicalDeviceMemoryProperties(physical, &memory);
    float prio = 1.0f;
    auto qi = vk::make<VkDeviceQueueCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO);
    qi.queueFamilyIndex = queue_family;
    qi.queueCount = 1;
    qi.pQueuePriorities = &prio;
    std::vector<const char*> exts;
    if (core.surface) exts.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
    auto di = vk::make<VkDeviceCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO);
    di.queueCreateInfoCount = 1;
    di.pQueueCreateInfos = &qi;
    di.enabledExtensionCount = std::uint32_t(exts.size());
    di.ppEnabledExtensionNames = exts.data();
    VkResult r = vkCreateDevice(physical, &di, nullptr, &core.device);
    if (r != VK_SUCCESS) return fail(ErrorCode::device_error, "cannot create the Vulkan device: {}", vk::result_name(r));
    vkGetDeviceQueue(core.device, queue_family, 0, &queue);
    auto pi = vk::make<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
    pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pi.queueFamilyIndex = queue_family;
    VkCommandPool p;
    ENGINE_VK_CHECK(vkCreateCommandPool(dev(), &pi, nullptr, &p));
    pool = own(dev(), p, vkDestroyCommandPool);
    return {};
  }

  core::Status choose_swap_format() {
    std::uint32_t n = 0;
    vkGetPhysicalDeviceSurfaceFormatsKHR(physical, core.surface, &n, nullptr);
    std::vector<VkSurfaceFormatKHR> fmts(n);
    vkGetPhysicalDeviceSurfaceFormatsKHR(physical, core.surface, &n, fmts.data());
    if (fmts.empty()) return fail(ErrorCode::device_error, "the window surface reports no formats (an X server at 16-bit depth? use 24)");
    color_format = fmts[0].format;
    for (const auto& f : fmts)
      if (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) color_format = f.format;
    return {};
  }

  void init_render_pass() {
    std::array<VkAttachmentDescription, 2> att{};
    att[0].format = color_format;
    att[0].samples = VK_SAMPLE_COUNT_1_BIT;
    att[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    att[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    att[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    att[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    att[0].finalLayout = core.surface ? VK_IMAGE_LAYOUT_PRESENT_SRC_KHR : VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    att[1].format = depth_format;
    att[1].samples = VK_SAMPLE_COUNT_1_BIT;
    att[1].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    att[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[1].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    att[1].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[1].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    att[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    VkAttachmentReference cref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkAttachmentReference dref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sub{};
    sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    sub.colorAttachmentCount = 1;
    sub.pColorAttachments = &cref;
    sub.pDepthStencilAttachment = &dref;
    std::array<VkSubpassDependency, 2> deps{};
    deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
    deps[0].dstSubpass = 0;
    deps[0].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                           VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
    deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                           VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    deps[0].srcAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT;
    deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                            VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT;
    deps[1].srcSubpass = 0;
    deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
    deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    deps[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT;
    deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    deps[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    auto ri = vk::make<VkRenderPassCreateInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO);
    ri.attachmentCount = 2;
    ri.pAttachments = att.data();
    ri.subpassCount = 1;
    ri.pSubpasses = &sub;
    ri.dependencyCount = std::uint32_t(deps.size());
    ri.pDependencies = deps.data();
    VkRenderPass rp;
    ENGINE_VK_CHECK(vkCreateRenderPass(dev(), &ri, nullptr, &rp));
    render_pass = own(dev(), rp, vkDestroyRenderPass);
  }

  vk::Unique<VkShaderModule> shader(const std::uint32_t* code, std::size_t bytes) {
    auto si = vk::make<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
    si.codeSize = bytes;
    si.pCode = code;
    VkShaderModule m;
    ENGINE_VK_CHECK(vkCreateShaderModule(dev(), &si, nullptr, &m));
    return own(dev(), m, vkDestroyShaderModule);
  }

  vk::Unique<VkPipeline> pipeline(VkPipelineLayout layout, const std::uint32_t* vs, std::size_t vs_bytes, const std::uint32_t* fs,
                                   std::size_t fs_bytes, bool lines_mode) {
    auto vm = shader(vs, vs_bytes), fm = shader(fs, fs_bytes);
    std::array<VkPipelineShaderStageCreateInfo, 2> stages{};
    for (auto& s : stages) s.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, s.pName = "main";
    stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT, stages[0].module = vm;
    stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT, stages[1].module = fm;
    VkVertexInputBindingDescription binding{0, std::uint32_t(lines_mode ? sizeof(LineVertex) : sizeof(GpuVertex)),
                                            VK_VERTEX_INPUT_RATE_VERTEX};
    std::vector<VkVertexInputAttributeDescription> attrs;
    if (lines_mode) {
      attrs = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 12}};
    } else {
      attrs = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(GpuVertex, position)},
               {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(GpuVertex, normal)},
               {2, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(GpuVertex, uv)},
               {3, 0, VK_FORMAT_R16G16B16A16_UINT, offsetof(GpuVertex, joints)},
               {4, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(GpuVertex, weights)}};
    }
    auto vi = vk::make<VkPipelineVertexInputStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO);
    vi.vertexBindingDescriptionCount = 1;
    vi.pVertexBindingDescriptions = &binding;
    vi.vertexAttributeDescriptionCount = std::uint32_t(attrs.size());
    vi.pVertexAttributeDescriptions = attrs.data();
    auto ia = vk::make<VkPipelineInputAssemblyStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO);
    ia.topology = lines_mode ? VK_PRIMITIVE_TOPOLOGY_LINE_LIST : VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    auto vp = vk::make<VkPipelineViewportStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO);
    vp.viewportCount = 1;
    vp.scissorCount = 1;
    auto rs = vk::make<VkPipelineRasterizationStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO);
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = VK_CULL_MODE_NONE;
    rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    rs.lineWidth = 1.0f;
    auto ms = vk::make<VkPipelineMultisampleStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO);
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    auto ds = vk::make<VkPipelineDepthStencilStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO);
    ds.depthTestEnable = VK_TRUE;
    ds.depthWriteEnable = VK_TRUE;
    ds.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
    VkPipelineColorBlendAttachmentState cb{};
    cb.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
    auto cbs = vk::make<VkPipelineColorBlendStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO);
    cbs.attachmentCount = 1;
    cbs.pAttachments = &cb;
    std::array<VkDynamicState, 2> dyn = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    auto dy = vk::make<VkPipelineDynamicStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO);
    dy.dynamicStateCount = 2;
    dy.pDynamicStates = dyn.data();
    auto pi = vk::make<VkGraphicsPipelineCreateInfo>(VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO);
    pi.stageCount = 2;
    pi.pStages = stages.data();
    pi.pVertexInputState = &vi;
    pi.pInputAssemblyState = &ia;
    pi.pViewportState = &vp;
    pi.pRasterizationState = &rs;
    pi.pMultisampleState = &ms;
    pi.pDepthStencilState = &ds;
    pi.pColorBlendState = &cbs;
    pi.pDynamicState = &dy;
    pi.layout = layout;
    pi.renderPass = render_pass;
    VkPipeline p;
    ENGINE_VK_CHECK(vkCreateGraphicsPipelines(dev(), VK_NULL_HANDLE, 1, &pi, nullptr, &p));
    return own(dev(), p, vkDestroyPipeline);
  }

  void init_pipelines() {
    std::array<VkDescriptorSetLayoutBinding, 2> sb{};
    sb[0] = {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
    sb[1] = {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr};
    auto li = vk::make<VkDescriptorSetLayoutCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
    li.bindingCount = 2;
    li.pBindings = sb.data();
    VkDescriptorSetLayout l;
    ENGINE_VK_CHECK(vkCreateDescriptorSetLayout(dev(), &li, nullptr, &l));
    scene_layout = own(dev(), l, vkDestroyDescriptorSetLayout);
    VkDescriptorSetLayoutBinding mb{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
    li.bindingCount = 1;
    li.pBindings = &mb;
    ENGINE_VK_CHECK(vkCreateDescriptorSetLayout(dev(), &li, nullptr, &l));
    material_layout = own(dev(), l, vkDestroyDescriptorSetLayout);

    std::array<VkDescriptorSetLayout, 2> sets = {scene_layout.get(), material_layout.get()};
    VkPushConstantRange pc{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(ScenePush)};
    auto pli = vk::make<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
    pli.setLayoutCount = 2;
    pli.pSetLayouts = sets.data();
    pli.pushConstantRangeCount = 1;
    pli.pPushConstantRanges = &pc;
    VkPipelineLayout pl;
    ENGINE_VK_CHECK(vkCreatePipelineLayout(dev(), &pli, nullptr, &pl));
    mesh_layout = own(dev(), pl, vkDestroyPipelineLayout);
    pli.setLayoutCount = 1;
    pli.pushConstantRangeCount = 0;
    ENGINE_VK_CHECK(vkCreatePipelineLayout(dev(), &pli, nullptr, &pl));
    line_layout = own(dev(), pl, vkDestroyPipelineLayout);

    mesh_pipeline = pipeline(mesh_layout, skinned_vert_spv, sizeof(skinned_vert_spv), skinned_frag_spv, sizeof(skinned_frag_spv), false);
    line_pipeline = pipeline(line_layout, lines_vert_spv, sizeof(lines_vert_spv), lines_frag_spv, sizeof(lines_frag_spv), true);

    std::array<VkDescriptorPoolSize, 3> sizes = {VkDescriptorPoolSize{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 16},
                                                 VkDescriptorPoolSize{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 16},
                                                 VkDescriptorPoolSize{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1024}};
    auto dpi = vk::make<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
    dpi.maxSets = 1024 + 16;
    dpi.poolSizeCount = std::uint32_t(sizes.size());
    dpi.pPoolSizes = sizes.data();
    VkDescriptorPool dp;
    ENGINE_VK_CHECK(vkCreateDescriptorPool(dev(), &dpi, nullptr, &dp));
    descriptor_pool = own(dev(), dp, vkDestroyDescriptorPool);

    auto si = vk::make<VkSamplerCreateInfo>(VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO);
    si.magFilter = si.minFilter = VK_FILTER_LINEAR;
    si.addressModeU = si.addressModeV = si.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
    si.maxLod = 0.0f;
    VkSampler s;
    ENGINE_VK_CHECK(vkCreateSampler(dev(), &si, nullptr, &s));
    sampler = own(dev(), s, vkDestroySampler);
    assets::ModelTexture w;
    w.width = w.height = 1;
    w.rgba = {255, 255, 255, 255};
    white = texture(w);
    white_set = texture_set(white);
  }

  void init_slots() {
    slots.resize(std::max<std::uint32_t>(1, desc.frames_in_flight));
    for (auto& s : slots) {
      auto ai = vk::make<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
      ai.commandPool = pool;
      ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
      ai.commandBufferCount = 1;
      ENGINE_VK_CHECK(vkAllocateCommandBuffers(dev(), &ai, &s.cmd));
      auto fi = vk::make<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
      fi.flags = VK_FENCE_CREATE_SIGNALED_BIT;
      VkFence f;
      ENGINE_VK_CHECK(vkCreateFence(dev(), &fi, nullptr, &f));
      s.fence = own(dev(), f, vkDestroyFence);
      auto sci = vk::make<VkSemaphoreCreateInfo>(VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO);
      VkSemaphore sem;
      ENGINE_VK_CHECK(vkCreateSemaphore(dev(), &sci, nullptr, &sem));
      s.acquired = own(dev(), sem, vkDestroySemaphore);
      s.scene = create_buffer(sizeof(SceneUbo), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, vk::MemoryDomain::upload);
      s.palette = create_buffer(64 * sizeof(glm::mat4), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryDomain::upload);
      s.lines = create_buffer(1024 * sizeof(LineVertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, vk::MemoryDomain::upload);
      auto dai = vk::make<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
      dai.descriptorPool = descriptor_pool;
      dai.descriptorSetCount = 1;
      VkDescriptorSetLayout l = scene_layout;
      dai.pSetLayouts = &l;
      ENGINE_VK_CHECK(vkAllocateDescriptorSets(dev(), &dai, &s.set));
      write_frame_set(s);
    }
  }

  // A colour + depth framebuffer of the render pass at the current extent.
  vk::Unique<VkFramebuffer> framebuffer(VkImageView color, VkImageView depth) {
    std::array<VkImageView, 2> views = {color, depth};
    auto fi = vk::make<VkFramebufferCreateInfo>(VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO);
    fi.renderPass = render_pass;
    fi.attachmentCount = 2;
    fi.pAttachments = views.data();
    fi.width = extent.width;
    fi.height = extent.height;
    fi.layers = 1;
    VkFramebuffer fb;
    ENGINE_VK_CHECK(vkCreateFramebuffer(dev(), &fi, nullptr, &fb));
    return own(dev(), fb, vkDestroyFramebuffer);
  }

  void init_headless_targets() {
    auto e = surface->extent();
    extent = {std::max(1u, e.width), std::max(1u, e.height)};
    for (auto& s : slots) {
      s.color = create_image(extent, color_format, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                             VK_IMAGE_ASPECT_COLOR_BIT);
      s.depth = create_image(extent, depth_format, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT);
      s.framebuffer = framebuffer(s.color.view, s.depth.view);
      s.readback = create_buffer(VkDeviceSize(extent.width) * extent.height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                 vk::MemoryDomain::readback);
    }
  }

  core::Status create_swapchain() {
    vkDeviceWaitIdle(dev());
    swap_framebuffers.clear();
    swap_views.clear();
    swap_rendered.clear();
    VkSurfaceCapabilitiesKHR caps;
    ENGINE_VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(physical, core.surface, &caps));
    auto e = surface->extent();
    extent = caps.currentExtent.width != 0xffffffffu ? caps.currentExtent : VkExtent2D{e.width, e.height};
    if (extent.width == 0 || extent.height == 0) return {};  // minimised: wait
    auto si = vk::make<VkSwapchainCreateInfoKHR>(VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR);
    si.surface = core.surface;
    si.minImageCount = std::max(caps.minImageCount, 2u);
    if (caps.maxImageCount) si.minImageCount = std::min(si.minImageCount, caps.maxImageCount);
    si.imageFormat = color_format;
    si.imageColorSpace = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
    si.imageExtent = extent;
    si.imageArrayLayers = 1;
    si.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
    si.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    si.preTransform = caps.currentTransform;
    si.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    si.presentMode = VK_PRESENT_MODE_FIFO_KHR;
    si.clipped = VK_TRUE;
    si.oldSwapchain = swapchain.get();
    VkSwapchainKHR sc;
    VkResult r = vkCreateSwapchainKHR(dev(), &si, nullptr, &sc);
    if (r != VK_SUCCESS) return fail(ErrorCode::device_error, "cannot create the swapchain: {}", vk::result_name(r));
    swapchain = own(dev(), sc, vkDestroySwapchainKHR);
    std::uint32_t n = 0;
    vkGetSwapchainImagesKHR(dev(), sc, &n, nullptr);
    swap_images.resize(n);
    vkGetSwapchainImagesKHR(dev(), sc, &n, swap_images.data());
    swap_depth = create_image(extent, depth_format, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT);
    for (VkImage img : swap_images) {
      swap_views.push_back(image_view(img, color_format, VK_IMAGE_ASPECT_COLOR_BIT));
      swap_framebuffers.push_back(framebuffer(swap_views.back(), swap_depth.view));
      auto sci = vk::make<VkSemaphoreCreateInfo>(VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO);
      VkSemaphore sem;
      ENGINE_VK_CHECK(vkCreateSemaphore(dev(), &sci, nullptr, &sem));
      swap_rendered.push_back(own(dev(), sem, vkDestroySemaphore));
    }
    return {};
  }

  void grow(vk::Buffer& buf, FrameSlot& slot, VkDeviceSize need, VkBufferUsageFlags usage, bool rewrite_set) {
    if (buf.size >= need) return;
    slot.garbage.push_back(std::move(buf));  // freed when this slot's fence next signals
    buf = create_buffer(std::max(need, slot.garbage.back().size * 2), usage, vk::MemoryDomain::upload);
    if (rewrite_set) write_frame_set(slot);
  }
};

// ---------------------------------------------------------------------------------------------

Camera Camera::frame_box(glm::vec3 lo, glm::vec3 hi, float aspect, float yaw_deg, float pitch_deg) {
  glm::vec3 c = 0.5f * (lo + hi);
  float r = std::max(0.5f * glm::length(hi - lo), 1e-3f);
  const float fov = glm::radians(40.0f);
  float dist = r / std::sin(0.5f * fov) * 1.02f;
  float yaw = glm::radians(yaw_deg), pitch = glm::radians(pitch_deg);
  glm::vec3 dir(std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch));
  Camera cam;
  cam.view = glm::lookAt(c + dir * dist, c, glm::vec3(0, 1, 0));
  cam.proj = glm::perspectiveRH_ZO(fov, aspect, dist * 0.05f, dist * 4.0f);
  cam.proj[1][1] *= -1.0f;  // Vulkan clip space has y down
  return cam;
}

ModelPose model_pose_matrices(const assets::ModelData& model, std::span<const assets::ModelNode> nodes) {
  ModelPose p;
  p.node_globals = assets::model_node_globals(nodes);
  for (std::size_t s = 0; s < model.skins.size(); ++s) {
    p.skin_offsets.push_back(std::uint32_t(p.palette.size()));
    assets::model_skin_palette(p.palette, model, int(s), p.node_globals);
  }
  return p;
}

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::~Renderer() = default;

core::Result<std::unique_ptr<Renderer>> Renderer::create(platform::Surface& surface, const RendererDesc& desc) {
  auto impl = std::make_unique<Impl>();
  impl->surface = &surface;
  impl->desc = desc;
  try {
    ENGINE_TRY_STATUS(impl->init_instance());
    ENGINE_TRY_STATUS(impl->init_device());
    if (impl->core.surface) ENGINE_TRY_STATUS(impl->choose_swap_format());
    impl->init_render_pass();
    impl->init_pipelines();
    impl->init_slots();
    if (impl->core.surface) ENGINE_TRY_STATUS(impl->create_swapchain());
    else impl->init_headless_targets();
  } catch (const core::FatalError& e) {
    return fail(ErrorCode::device_error, "Vulkan initialisation failed: {}", e.what());
  }
  return std::unique_ptr<Renderer>(new Renderer(std::move(impl)));
}

core::Result<ModelHandle> Renderer::upload_model(const assets::ModelData& model) {
  auto& I = *impl_;
  GpuModel gm;
  for (const auto& mesh : model.meshes) {
    std::vector<GpuPrimitive> prims;
    for (const auto& p : mesh.primitives) {
      std::vector<GpuVertex> v(p.positions.size());
      for (std::size_t i = 0; i < v.size(); ++i) {
        v[i].position = p.positions[i];
        v[i].normal = p.normals[i];
        v[i].uv = p.uvs[i];
        v[i].joints = p.joints.empty() ? glm::u16vec4(0) : p.joints[i];
        v[i].weights = p.weights.empty() ? glm::vec4(1, 0, 0, 0) : p.weights[i];
      }
      GpuPrimitive gp;
      gp.vertices = I.device_buffer(v.data(), v.size() * sizeof(GpuVertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
      gp.indices = I.device_buffer(p.indices.data(), p.indices.size() * 4, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
      gp.index_count = std::uint32_t(p.indices.size());
      gp.material = p.material;
      gp.skinned = !p.joints.empty();
      prims.push_back(std::move(gp));
    }
    gm.meshes.push_back(std::move(prims));
  }
  for (const auto& n : model.nodes) gm.nodes.push_back({n.mesh, n.skin});
  for (const auto& t : model.textures) {
    if (t.rgba.empty()) {
      gm.textures.emplace_back();
      gm.texture_sets.push_back(I.white_set);
      continue;
    }
    gm.textures.push_back(I.texture(t));
    gm.texture_sets.push_back(I.texture_set(gm.textures.back()));
  }
  for (const auto& m : model.materials) {
    gm.material_colors.push_back(m.base_color);
    gm.material_texture.push_back(m.texture);
  }
  I.models.push_back(std::move(gm));
  return ModelHandle{std::uint32_t(I.models.size() - 1)};
}

core::Result<bool> Renderer::begin_frame(const Camera& camera, const Light& light) {
  auto& I = *impl_;
  ENGINE_ASSERT(!I.in_frame, "begin_frame twice");
  FrameSlot& s = I.slots[I.frame % I.slots.size()];
  auto t0 = std::chrono::steady_clock::now();
  VkFence f = s.fence;
  ENGINE_VK_CHECK(vkWaitForFences(I.dev(), 1, &f, VK_TRUE, UINT64_MAX));
  I.stats.wait_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  s.garbage.clear();
  if (I.core.surface) {
    auto e = I.surface->extent();
    if (e.width == 0 || e.height == 0) return false;  // minimised
    if (!I.swapchain || e.width != I.extent.width || e.height != I.extent.height) ENGINE_TRY_STATUS(I.create_swapchain());
    if (!I.swapchain) return false;
    VkResult r = vkAcquireNextImageKHR(I.dev(), I.swapchain, UINT64_MAX, s.acquired, VK_NULL_HANDLE, &I.swap_index);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) {
      ENGINE_TRY_STATUS(I.create_swapchain());
      return false;
    }
    if (r != VK_SUCCESS && r != VK_SUBOPTIMAL_KHR) return fail(ErrorCode::device_error, "vkAcquireNextImageKHR: {}", vk::result_name(r));
  }
  I.scene_ubo.view_proj = camera.view_proj();
  I.scene_ubo.light_dir = glm::vec4(glm::normalize(light.direction), 0);
  I.scene_ubo.light_color = glm::vec4(light.color, 1);
  I.scene_ubo.ambient = glm::vec4(light.ambient, 1);
  I.palette.clear();
  I.lines.clear();
  I.draws.clear();
  I.in_frame = true;
  return true;
}

void Renderer::draw_model(ModelHandle model, const ModelPose& pose, const DrawOptions& options) {
  auto& I = *impl_;
  ENGINE_ASSERT(I.in_frame && model.id < I.models.size(), "draw_model outside a frame or bad handle");
  DrawCall d;
  d.model = model.id;
  d.palette_base = std::uint32_t(I.palette.size());
  I.palette.insert(I.palette.end(), pose.palette.begin(), pose.palette.end());
  d.node_globals = pose.node_globals;
  d.skin_offsets = pose.skin_offsets;
  d.options = options;
  I.draws.push_back(std::move(d));
}

void Renderer::draw_lines(std::span<const LineVertex> lines) {
  impl_->lines.insert(impl_->lines.end(), lines.begin(), lines.end());
}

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
  const std::size_t slot_index = I.frame % I.slots.size();
  FrameSlot& s = I.slots[slot_index];
  auto t0 = std::chrono::steady_clock::now();
  I.grow(s.palette, s, std::max<std::size_t>(1, I.palette.size()) * sizeof(glm::mat4), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  I.grow(s.lines, s, std::max<std::size_t>(1, I.lines.size()) * sizeof(LineVertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, false);
  std::memcpy(s.scene.mapped, &I.scene_ubo, sizeof(SceneUbo));
  if (!I.palette.empty()) std::memcpy(s.palette.mapped, I.palette.data(), I.palette.size() * sizeof(glm::mat4));
  if (!I.lines.empty()) std::memcpy(s.lines.mapped, I.lines.data(), I.lines.size() * sizeof(LineVertex));

  VkCommandBuffer cmd = s.cmd;
  ENGINE_VK_CHECK(vkResetCommandBuffer(cmd, 0));
  auto bi = vk::make<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  ENGINE_VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
  std::array<VkClearValue, 2> clear{};
  clear[0].color = {{I.desc.clear_color.r, I.desc.clear_color.g, I.desc.clear_color.b, 1.0f}};
  clear[1].depthStencil = {1.0f, 0};
  auto rp = vk::make<VkRenderPassBeginInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO);
  rp.renderPass = I.render_pass;
  rp.framebuffer = I.core.surface ? I.swap_framebuffers[I.swap_index].get() : s.framebuffer.get();
  rp.renderArea = {{0, 0}, I.extent};
  rp.clearValueCount = 2;
  rp.pClearValues = clear.data();
  vkCmdBeginRenderPass(cmd, &rp, VK_SUBPASS_CONTENTS_INLINE);
  VkViewport vp{0, 0, float(I.extent.width), float(I.extent.height), 0, 1};
  VkRect2D sc{{0, 0}, I.extent};
  vkCmdSetViewport(cmd, 0, 1, &vp);
  vkCmdSetScissor(cmd, 0, 1, &sc);

  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, I.mesh_pipeline);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, I.mesh_layout, 0, 1, &s.set, 0, nullptr);
  for (const auto& d : I.draws) {
    const GpuModel& gm = I.models[d.model];
    for (std::size_t n = 0; n < gm.nodes.size(); ++n) {
      const auto& node = gm.nodes[n];
      if (node.mesh < 0) continue;
      for (const auto& prim : gm.meshes[std::size_t(node.mesh)]) {
        ScenePush pc{};
        pc.model = d.node_globals[n];
        glm::vec4 color(1.0f);
        VkDescriptorSet tex = I.white_set;
        bool has_tex = false;
        if (prim.material >= 0) {
          color = gm.material_colors[std::size_t(prim.material)];
          int t = gm.material_texture[std::size_t(prim.material)];
          if (t >= 0) tex = gm.texture_sets[std::size_t(t)], has_tex = true;
        }
        pc.base_color = d.options.override_color ? d.options.tint : color * d.options.tint;
        if (d.options.override_color) has_tex = false;
        pc.skinned = (prim.skinned && node.skin >= 0) ? 1u : 0u;
        pc.palette_offset = pc.skinned ? d.palette_base + d.skin_offsets[std::size_t(node.skin)] : 0u;
        pc.flags = d.options.unlit ? 1u : 0u;
        pc.has_texture = has_tex ? 1u : 0u;
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, I.mesh_layout, 1, 1, &tex, 0, nullptr);
        vkCmdPushConstants(cmd, I.mesh_layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(pc), &pc);
        VkDeviceSize off = 0;
        VkBuffer vb = prim.vertices.buffer;
        vkCmdBindVertexBuffers(cmd, 0, 1, &vb, &off);
        vkCmdBindIndexBuffer(cmd, prim.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
        vkCmdDrawIndexed(cmd, prim.index_count, 1, 0, 0, 0);
      }
    }
  }
  if (!I.lines.empty()) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, I.line_pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, I.line_layout, 0, 1, &s.set, 0, nullptr);
    VkDeviceSize off = 0;
    VkBuffer lb = s.lines.buffer;
    vkCmdBindVertexBuffers(cmd, 0, 1, &lb, &off);
    vkCmdDraw(cmd, std::uint32_t(I.lines.size()), 1, 0, 0);
  }
  if (I.ui && I.ui_frame) {
    ImGui::Render();
    ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
    I.ui_frame = false;
  }
  vkCmdEndRenderPass(cmd);
  if (!I.core.surface) {
    VkBufferImageCopy c{};
    c.bufferRowLength = 0;  // tightly packed rows: the readback's row pitch is width * 4
    c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    c.imageExtent = {I.extent.width, I.extent.height, 1};
    vkCmdCopyImageToBuffer(cmd, s.color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, s.readback.buffer, 1, &c);
    auto hb = vk::make<VkBufferMemoryBarrier>(VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER);
    hb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    hb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    hb.srcQueueFamilyIndex = hb.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    hb.buffer = s.readback.buffer;
    hb.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1, &hb, 0, nullptr);
  }
  ENGINE_VK_CHECK(vkEndCommandBuffer(cmd));
  I.stats.record_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  VkFence f = s.fence;
  ENGINE_VK_CHECK(vkResetFences(I.dev(), 1, &f));
  auto si = vk::make<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
  VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  VkSemaphore acquired = s.acquired;
  VkSemaphore rendered = VK_NULL_HANDLE;
  if (I.core.surface) {
    rendered = I.swap_rendered[I.swap_index];
    si.waitSemaphoreCount = 1;
    si.pWaitSemaphores = &acquired;
    si.pWaitDstStageMask = &wait_stage;
    si.signalSemaphoreCount = 1;
    si.pSignalSemaphores = &rendered;
  }
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  ENGINE_VK_CHECK(vkQueueSubmit(I.queue, 1, &si, f));
  s.submitted = true;
  I.last_submitted = int(slot_index);
  if (I.core.surface) {
    auto pi = vk::make<VkPresentInfoKHR>(VK_STRUCTURE_TYPE_PRESENT_INFO_KHR);
    pi.waitSemaphoreCount = 1;
    pi.pWaitSemaphores = &rendered;
    pi.swapchainCount = 1;
    VkSwapchainKHR sc2 = I.swapchain;
    pi.pSwapchains = &sc2;
    pi.pImageIndices = &I.swap_index;
    VkResult r = vkQueuePresentKHR(I.queue, &pi);
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) ENGINE_TRY_STATUS(I.create_swapchain());
    else if (r != VK_SUCCESS) return fail(ErrorCode::device_error, "vkQueuePresentKHR: {}", vk::result_name(r));
  }
  ++I.frame;
  ++I.stats.frames;
  return {};
}

core::Result<RgbaImage> Renderer::read_pixels() {
  auto& I = *impl_;
  if (I.core.surface) return fail(ErrorCode::unsupported, "read_pixels: only headless renderers read back");
  if (I.last_submitted < 0) return fail(ErrorCode::invalid_argument, "read_pixels: no frame rendered yet");
  FrameSlot& s = I.slots[std::size_t(I.last_submitted)];
  VkFence f = s.fence;
  ENGINE_VK_CHECK(vkWaitForFences(I.dev(), 1, &f, VK_TRUE, UINT64_MAX));
  RgbaImage img;
  img.width = I.extent.width;
  img.height = I.extent.height;
  img.pixels.resize(std::size_t(img.width) * img.height * 4);
  std::memcpy(img.pixels.data(), s.readback.mapped, img.pixels.size());
  return img;
}

core::Status Renderer::enable_ui(platform::GlfwSurface* window) {
  auto& I = *impl_;
  if (I.ui) return {};
  std::array<VkDescriptorPoolSize, 1> sizes = {VkDescriptorPoolSize{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16}};
  auto dpi = vk::make<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
  dpi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  dpi.maxSets = 16;
  dpi.poolSizeCount = 1;
  dpi.pPoolSizes = sizes.data();
  VkDescriptorPool dp;
  ENGINE_VK_CHECK(vkCreateDescriptorPool(I.dev(), &dpi, nullptr, &dp));
  I.ui_pool = own(I.dev(), dp, vkDestroyDescriptorPool);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::StyleColorsDark();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini written into the working folder
  if (window) {
    if (!ImGui_ImplGlfw_InitForVulkan(static_cast<GLFWwindow*>(window->native_handle()), true))
      return fail(ErrorCode::device_error, "ImGui GLFW backend failed to initialise");
    I.ui_glfw = true;
  }
  ImGui_ImplVulkan_InitInfo info{};
  info.Instance = I.core.instance;
  info.PhysicalDevice = I.physical;
  info.Device = I.dev();
  info.QueueFamily = I.queue_family;
  info.Queue = I.queue;
  info.DescriptorPool = I.ui_pool;
  info.MinImageCount = 2;
  info.ImageCount = std::max<std::uint32_t>(2, std::uint32_t(std::max(I.swap_images.size(), I.slots.size())));
  info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  if (!ImGui_ImplVulkan_Init(&info, I.render_pass)) return fail(ErrorCode::device_error, "ImGui Vulkan backend failed to initialise");
  I.one_shot([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
  ImGui_ImplVulkan_DestroyFontUploadObjects();
  I.ui = true;
  return {};
}

void Renderer::ui_new_frame(float dt_s) {
  auto& I = *impl_;
  if (!I.ui) return;
  ImGui_ImplVulkan_NewFrame();
  if (I.ui_glfw) {
    ImGui_ImplGlfw_NewFrame();
  } else {
    auto& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(float(I.extent.width), float(I.extent.height));
    io.DeltaTime = dt_s > 0 ? dt_s : 1.0f / 60.0f;
  }
  ImGui::NewFrame();
  I.ui_frame = true;
}

std::string Renderer::device_name() const { return impl_->props.deviceName; }
std::uint32_t Renderer::validation_messages() const { return impl_->validation_count.load(); }
const FrameStats& Renderer::stats() const { return impl_->stats; }
platform::Extent Renderer::extent() const { return {impl_->extent.width, impl_->extent.height}; }

std::vector<LineVertex> body_skeleton_lines(const anim::BodyFrame& frame, const glm::mat4& transform, glm::vec3 color,
                                            glm::vec3 inferred_color) {
  std::vector<LineVertex> out;
  for (auto [a, b] : anim::body_bones()) {
    float ca = frame.conf(a), cb = frame.conf(b);
    if (ca <= 0.0f || cb <= 0.0f) continue;
    glm::vec3 pa = glm::vec3(transform * glm::vec4(frame[a], 1.0f)), pb = glm::vec3(transform * glm::vec4(frame[b], 1.0f));
    glm::vec3 c = (ca < 1.0f || cb < 1.0f) ? inferred_color : color;
    out.push_back({pa, c});
    out.push_back({pb, c});
  }
  return out;
}

core::Status write_png(const std::filesystem::path& path, const RgbaImage& image) {
  stbi_write_png_compression_level = 2;  // frame sequences: speed over the last few percent of size
  std::string bytes;
  auto sink = [](void* ctx, void* data, int size) { static_cast<std::string*>(ctx)->append(static_cast<char*>(data), std::size_t(size)); };
  if (!stbi_write_png_to_func(sink, &bytes, int(image.width), int(image.height), 4, image.pixels.data(), int(image.width * 4)))
    return fail(ErrorCode::io_error, "{}: PNG encoding failed", path.string());
  return core::write_file_atomic(path, bytes);
}

}  // namespace engine::render
