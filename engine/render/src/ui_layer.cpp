// The ImGui layer: ImGui's Vulkan backend recording into the renderer's render pass as its
// overlay, and (with a window) ImGui's GLFW backend for input. The only file of engine/render
// that includes GLFW or ImGui; it builds into its own library (engine::render_ui).

#include <engine/render/ui_layer.hpp>

#include "renderer_impl.hpp"

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>

#include <algorithm>
#include <array>

namespace engine::render {

using core::ErrorCode;
using core::fail;

struct UiLayer::Impl final : Overlay {
  Renderer::Impl* renderer = nullptr;
  ImGuiContext* context = nullptr;
  vk::Unique<VkDescriptorPool> pool;
  bool vulkan = false, glfw = false, frame = false;

  void record(const FrameContext& f) override {
    if (!frame) return;
    ImGui::SetCurrentContext(context);
    ImGui::Render();
    ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), f.cmd);
    frame = false;
  }

  // The backends hold the device's objects and the window's callbacks, and the renderer needs
  // its surface alive: both are still there when the renderer calls this, as they are when the
  // layer goes first. Afterwards the layer is only its ImGui context.
  void detach() override {
    if (context) {
      ImGui::SetCurrentContext(context);
      if (vulkan) ImGui_ImplVulkan_Shutdown();
      if (glfw) ImGui_ImplGlfw_Shutdown();
    }
    vulkan = glfw = frame = false;
    pool.reset();
    renderer = nullptr;
  }

  ~Impl() override {
    if (renderer) {
      vkDeviceWaitIdle(*renderer->device);
      if (renderer->overlay == this) renderer->overlay = nullptr;
      detach();
    }
    if (context) {
      ImGui::SetCurrentContext(context);
      if (vulkan) ImGui_ImplVulkan_Shutdown();
      if (glfw) ImGui_ImplGlfw_Shutdown();
      ImGui::DestroyContext(context);
    }
  }
};

UiLayer::UiLayer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
UiLayer::~UiLayer() = default;

core::Result<std::unique_ptr<UiLayer>> UiLayer::create(Renderer& renderer, platform::GlfwSurface* window) {
  auto& R = renderer.internals();
  if (R.overlay) return fail(ErrorCode::invalid_argument, "the renderer already has an overlay");
  auto impl = std::make_unique<Impl>();
  impl->renderer = &R;
  Device& dev = *R.device;
  try {
    std::array<VkDescriptorPoolSize, 1> sizes = {VkDescriptorPoolSize{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16}};
    auto dpi = vk::make<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
    dpi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
    dpi.maxSets = 16;
    dpi.poolSizeCount = 1;
    dpi.pPoolSizes = sizes.data();
    VkDescriptorPool dp;
    ENGINE_VK_CHECK(vkCreateDescriptorPool(dev, &dpi, nullptr, &dp));
    impl->pool = vk::own(dev.get(), dp, vkDestroyDescriptorPool);
    IMGUI_CHECKVERSION();
    ImGuiContext* previous = ImGui::GetCurrentContext();
    impl->context = ImGui::CreateContext();
    ImGui::SetCurrentContext(impl->context);
    ImGui::StyleColorsDark();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini written into the working folder
    if (window) {
      if (!ImGui_ImplGlfw_InitForVulkan(static_cast<GLFWwindow*>(window->native_handle()), true)) {
        ImGui::SetCurrentContext(previous);
        return fail(ErrorCode::device_error, "ImGui GLFW backend failed to initialise");
      }
      impl->glfw = true;
    }
    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = dev.instance();
    info.PhysicalDevice = dev.physical();
    info.Device = dev.get();
    info.QueueFamily = dev.queue_family();
    info.Queue = dev.queue();
    info.DescriptorPool = impl->pool;
    info.MinImageCount = 2;
    info.ImageCount = std::max<std::uint32_t>(2, std::max(R.target->image_count(), std::uint32_t(R.slots.size())));
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    if (!ImGui_ImplVulkan_Init(&info, R.target->render_pass())) {
      ImGui::SetCurrentContext(previous);
      return fail(ErrorCode::device_error, "ImGui Vulkan backend failed to initialise");
    }
    impl->vulkan = true;
    dev.one_shot([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
    ImGui_ImplVulkan_DestroyFontUploadObjects();
  } catch (const core::FatalError& e) {
    return fail(ErrorCode::device_error, "ImGui layer: {}", e.what());
  }
  R.overlay = impl.get();
  return std::unique_ptr<UiLayer>(new UiLayer(std::move(impl)));
}

void UiLayer::new_frame(float dt_s) {
  auto& I = *impl_;
  if (!I.renderer) return;  // its renderer has gone: nothing to draw into
  ImGui::SetCurrentContext(I.context);
  ImGui_ImplVulkan_NewFrame();
  if (I.glfw) {
    ImGui_ImplGlfw_NewFrame();
  } else {
    auto& io = ImGui::GetIO();
    const VkExtent2D e = I.renderer->target->extent();
    io.DisplaySize = ImVec2(float(e.width), float(e.height));
    io.DeltaTime = dt_s > 0 ? dt_s : 1.0f / 60.0f;
  }
  ImGui::NewFrame();
  I.frame = true;
}

ImGuiContext* UiLayer::context() const { return impl_->context; }

bool UiLayer::attached() const { return impl_->renderer != nullptr; }

}  // namespace engine::render
