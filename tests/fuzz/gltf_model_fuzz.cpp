// glTF/GLB models for drawing (gltf_parse_model, which gltf_load_model reads files through), then
// what the renderer does with one: poses at a few times, node globals, skin palettes, bounds.
#include <engine/assets/gltf_model.hpp>

#include "fuzz_support.hpp"

using namespace engine;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string name = "fuzz.glb";
  // no base folder: an input naming external files gets an error, the fuzzer never reads a file
  auto model = assets::gltf_parse_model(fuzz::as_text(data, size), name, {});
  if (!model) {
    fuzz::check_error(model.error(), name);
    return 0;
  }
  for (const auto& n : model->nodes) fuzz::check_name(n.name);
  for (const auto& a : model->animations) fuzz::check_name(a.name);
  for (int a = -1; a < int(model->animations.size()) && a < 4; ++a) {
    const float duration = a >= 0 ? model->animations[std::size_t(a)].duration_s : 0.0f;
    for (float t : {0.0f, 0.37f * duration, duration}) {
      auto nodes = assets::model_pose(*model, a, t);
      auto globals = assets::model_node_globals(nodes);
      glm::vec3 lo, hi;
      assets::model_bounds(*model, globals, lo, hi);
    }
  }
  return 0;
}
