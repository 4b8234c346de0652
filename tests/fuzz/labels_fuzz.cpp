// labels.csv (labels_parse, which labels_load reads files through).
#include <engine/assets/labels.hpp>

#include "fuzz_support.hpp"

using namespace engine;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string name = "fuzz/labels.csv";
  auto rows = assets::labels_parse(fuzz::as_text(data, size), name);
  if (!rows) {
    fuzz::check_error(rows.error(), name);
    return 0;
  }
  for (const auto& r : *rows) {
    fuzz::check_name(r.label);
    for (const auto& [k, v] : r.columns)
      if (k != "file") fuzz::check_name(k), fuzz::check_name(v);
  }
  return 0;
}
