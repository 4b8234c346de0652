# The renderer core (device, targets, resources, pipelines, passes): Vulkan only, no ImGui, no GLFW.
engine_add_library(NAME engine_render ALIAS engine::render
  SOURCES src/vk.cpp src/device.cpp src/resources.cpp src/pipeline.cpp
          src/target.cpp src/offscreen_target.cpp src/swapchain_target.cpp
          src/mesh_pass.cpp src/line_pass.cpp src/renderer.cpp
          src/draw_helpers.cpp src/png.cpp src/environment.cpp src/video.cpp
  DEPS engine::platform engine::assets engine::anim engine::core Vulkan::Vulkan glm::glm
  PRIVATE_DEPS PkgConfig::STB)
target_include_directories(engine_render PRIVATE ${CMAKE_BINARY_DIR}/shaders)
add_dependencies(engine_render engine_shaders)

# The optional Dear ImGui overlay (ui_layer.hpp); ImGui is public: the app calls ImGui:: itself.
engine_add_library(NAME engine_render_ui ALIAS engine::render_ui
  SOURCES src/ui_layer.cpp
  DEPS engine::render PkgConfig::IMGUI
  PRIVATE_DEPS glfw)
