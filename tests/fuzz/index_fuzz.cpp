// Motion index files (index_deserialize, which index_load reads files through), then a query on
// what loaded: the forest walk, the ranking and the time-weighted re-ranking over the stored clip
// bodies. A checksum over everything else ends the file; for inputs of even length the target
// writes the right one there, so that the fuzzer reaches the content checks behind it (files whose
// checksum is right but whose content is wrong) as well as the checksum check itself.
#include <engine/assets/body_stream_io.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/text.hpp>
#include <motion_search/motion_index.hpp>

#include "fuzz_support.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using namespace engine;

namespace {

std::vector<anim::BodyFrame>* g_stream = nullptr;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  const auto path = core::assets_dir() / "motion" / "streams" / "p5_kick.csv";
  auto stream = assets::body_stream_load(path);
  if (!stream) {
    std::fprintf(stderr, "index_fuzz: %s (set ENGINE_ASSETS_DIR)\n", stream.error().message.c_str());
    std::exit(2);
  }
  g_stream = new std::vector<anim::BodyFrame>(stream->frames);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string name = "fuzz.idx";
  std::string bytes(reinterpret_cast<const char*>(data), size);
  if (size >= 8 && size % 2 == 0) {
    const std::uint64_t sum = core::fnv1a64(std::string_view(bytes).substr(0, size - 8));
    std::memcpy(bytes.data() + size - 8, &sum, 8);
  }
  auto index = motion_search::index_deserialize(bytes, name);
  if (!index) {
    fuzz::check_error(index.error(), name);
    return 0;
  }
  for (const auto& c : index->clips) fuzz::check_name(c.name), fuzz::check_name(c.label);
  motion_search::QueryOptions plain;
  motion_search::QueryOptions weighted;
  weighted.time_confidence = {{0.0, 1.0, 0.5}};
  for (const auto* options : {&plain, &weighted}) {
    auto r = motion_search::index_query(*index, *g_stream, -1.0, *options);
    if (!r) fuzz::check_text(r.error().message, "query error");
  }
  return 0;
}
