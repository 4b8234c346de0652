# The fuzz build: every library instrumented for libFuzzer's coverage (fuzzer-no-link) and
# checked by ASan and UBSan; the fuzz targets themselves link libFuzzer's main (engine_add_fuzzer
# in tests/fuzz). UBSan aborts on its first report, so the fuzzer sees it as a crash.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ENGINE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ "
                      "(Debian packages clang and libclang-rt-14-dev), or run tools/fuzz.sh")
endif()
if(ENGINE_SANITIZE)
  message(FATAL_ERROR "ENGINE_FUZZ sets its own sanitizers; leave ENGINE_SANITIZE empty")
endif()
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
add_link_options(-fsanitize=address,undefined)
