// MSR Action3D skeleton text files (msr3d_parse, which msr3d_load reads files through).
#include <engine/assets/kinect_datasets.hpp>

#include "fuzz_support.hpp"

using namespace engine;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string name = "fuzz_msr3d.txt";
  auto stream = assets::msr3d_parse(fuzz::as_text(data, size), name);
  if (!stream) fuzz::check_error(stream.error(), name);
  return 0;
}
