# One libFuzzer target per parser (tools/fuzz.sh builds, seeds and runs them; docs/RELIABILITY.md).
# Built only with ENGINE_FUZZ (clang, ASan + UBSan).
add_library(engine_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(engine_fuzz_support PUBLIC engine::assets engine::core)
engine_set_warnings(engine_fuzz_support)

function(engine_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_link_libraries(${name}_fuzz PRIVATE engine_fuzz_support ${ARG_DEPS})
  target_compile_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  engine_set_warnings(${name}_fuzz)
endfunction()

engine_add_fuzzer(bvh DEPS engine::assets)
engine_add_fuzzer(gltf_model DEPS engine::assets)
engine_add_fuzzer(gltf_anim DEPS engine::assets)
engine_add_fuzzer(deepmimic DEPS engine::assets)
engine_add_fuzzer(body_stream DEPS engine::assets)
engine_add_fuzzer(utkinect DEPS engine::assets)
engine_add_fuzzer(msr3d DEPS engine::assets)
engine_add_fuzzer(msrc12 DEPS engine::assets)
engine_add_fuzzer(labels DEPS engine::assets)
engine_add_fuzzer(body_map DEPS engine::assets engine::anim)
engine_add_fuzzer(index DEPS motion_search::motion_search)
engine_add_fuzzer(sensor_model DEPS engine::anim)
engine_add_fuzzer(oni DEPS engine::input)

# Small valid seeds from real files (tools/fuzz.sh): a motion index, GLBs, short DeepMimic motions.
add_executable(fuzz_make_seed make_seed.cpp)
target_link_libraries(fuzz_make_seed PRIVATE motion_search::motion_search TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
engine_set_warnings(fuzz_make_seed)
