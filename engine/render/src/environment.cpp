// The only place the renderer's environment variables are read, and only when a program asks
// (at the top of main): the renderer itself takes everything from RendererDesc.

#include <engine/render/renderer.hpp>

#include <cstdlib>
#include <string>

namespace engine::render {

RendererDesc renderer_desc_from_environment(RendererDesc desc) {
  if (const char* v = std::getenv("ENGINE_VK_VALIDATION"); v && std::string(v) == "1") desc.validation = true;
  if (const char* d = std::getenv("ENGINE_VK_DEVICE"); d && *d) desc.device_name = d;
  return desc;
}

RendererDesc renderer_desc_from_environment(bool validation) {
  RendererDesc desc;
  desc.validation = validation;
  return renderer_desc_from_environment(desc);
}

}  // namespace engine::render
