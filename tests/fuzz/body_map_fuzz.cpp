// Body map files (body_map_parse, which body_map_load reads files through), on the skeleton of a
// clip of the embedded motion library, with and without the automatic mapping underneath; then the
// standing height the mapping gives.
#include <engine/anim/body_map.hpp>
#include <engine/assets/bvh.hpp>
#include <engine/core/fs.hpp>

#include "fuzz_support.hpp"

#include <cstdio>
#include <cstdlib>

using namespace engine;

namespace {
anim::Skeleton* g_skeleton = nullptr;
anim::BodyMapping* g_automatic = nullptr;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  const auto path = core::assets_dir() / "motion" / "clips" / "p1_walk.bvh";
  auto clip = assets::bvh_load(path);
  if (!clip) {
    std::fprintf(stderr, "body_map_fuzz: %s (set ENGINE_ASSETS_DIR)\n", clip.error().message.c_str());
    std::exit(2);
  }
  g_skeleton = new anim::Skeleton(clip->skeleton);
  g_automatic = new anim::BodyMapping(anim::body_map_auto(*g_skeleton).value());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string name = "fuzz.map";
  const bool with_base = size > 0 && (data[0] & 1);
  auto mapping = anim::body_map_parse(fuzz::as_text(data, size), name, *g_skeleton, with_base ? g_automatic : nullptr);
  if (!mapping) {
    fuzz::check_error(mapping.error(), name);
    return 0;
  }
  (void)anim::body_standing_height(*g_skeleton, *mapping);
  return 0;
}
