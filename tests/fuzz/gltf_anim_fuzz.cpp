// glTF/GLB animations as clips (gltf_parse_animations, which gltf_load_animations reads files
// through): the node skeleton, every sampler, resampling.
#include <engine/assets/motion_import.hpp>

#include "fuzz_support.hpp"

using namespace engine;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string name = "fuzz.glb";
  auto clips = assets::gltf_parse_animations(fuzz::as_text(data, size), name, {});
  if (!clips) {
    fuzz::check_error(clips.error(), name);
    return 0;
  }
  for (const auto& c : *clips) {
    fuzz::check_name(c.name);
    for (const auto& n : c.skeleton.names()) fuzz::check_name(n);
  }
  return 0;
}
