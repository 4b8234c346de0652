engine_add_library(NAME engine_platform ALIAS engine::platform
  SOURCES src/glfw_surface.cpp
  DEPS engine::core Vulkan::Vulkan
  PRIVATE_DEPS glfw)
