engine_add_library(NAME engine_render ALIAS engine::render
  SOURCES src/renderer.cpp src/video.cpp
  DEPS engine::platform engine::assets engine::anim engine::core Vulkan::Vulkan glm::glm
  PRIVATE_DEPS PkgConfig::STB PkgConfig::IMGUI glfw)
target_include_directories(engine_render PRIVATE ${CMAKE_BINARY_DIR}/shaders)
add_dependencies(engine_render engine_shaders)
