// MSRC-12 skeleton CSV and its .tagstream (msrc12_parse and msrc12_add_tags, which msrc12_load
// reads files through). Input: CSV, or CSV NUL TAGSTREAM.
#include <engine/assets/kinect_datasets.hpp>

#include "fuzz_support.hpp"

using namespace engine;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string name = "fuzz_msrc12.csv", tags_name = "fuzz_msrc12.tagstream";
  auto [csv, tags] = fuzz::split_at_nul(fuzz::as_text(data, size));
  auto stream = assets::msrc12_parse(csv, name);
  if (!stream) {
    fuzz::check_error(stream.error(), name);
    return 0;
  }
  if (tags)
    if (auto st = assets::msrc12_add_tags(*stream, *tags, tags_name); !st) fuzz::check_error(st.error(), tags_name);
  return 0;
}
