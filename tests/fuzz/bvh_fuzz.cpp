// BVH import (bvh_parse, which bvh_load reads files through), then what a clip goes on to: the BVH
// writer and the automatic body mapping.
#include <engine/anim/body_map.hpp>
#include <engine/assets/bvh.hpp>

#include "fuzz_support.hpp"

using namespace engine;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string name = "fuzz.bvh";
  auto clip = assets::bvh_parse(fuzz::as_text(data, size), name);
  if (!clip) {
    fuzz::check_error(clip.error(), name);
    return 0;
  }
  for (const auto& n : clip->skeleton.names()) fuzz::check_name(n);
  (void)assets::bvh_write(*clip);
  if (auto mapping = anim::body_map_auto(clip->skeleton)) (void)anim::body_standing_height(clip->skeleton, *mapping);
  return 0;
}
