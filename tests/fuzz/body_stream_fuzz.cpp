// Body-stream CSV (body_stream_parse, which body_stream_load reads files through), then the writer.
#include <engine/assets/body_stream_io.hpp>

#include "fuzz_support.hpp"

using namespace engine;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string name = "fuzz.csv";
  auto stream = assets::body_stream_parse(fuzz::as_text(data, size), name);
  if (!stream) {
    fuzz::check_error(stream.error(), name);
    return 0;
  }
  for (const auto& [k, v] : stream->meta) fuzz::check_name(k), fuzz::check_name(v);
  (void)assets::body_stream_write(*stream);
  return 0;
}
