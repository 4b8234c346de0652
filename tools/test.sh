#!/usr/bin/env bash
# Quick start 2: the same set-up, then the whole test suite, three ways. Exits non-zero on any
# failure. Extra arguments go to every ctest run (e.g. -LE slow, -L slow, -R Bvh).
#   1. build/ (Release): the suite with ctest
#   2. build-asan/ (AddressSanitizer + UndefinedBehaviorSanitizer, RelWithDebInfo): the same suite
#   3. build-fuzz/ (clang, libFuzzer): every parser's fuzz target for a short fixed run (tools/fuzz.sh)
# ENGINE_TEST_SANITIZE=0 or ENGINE_TEST_FUZZ=0 leave out 2 or 3 (for a quick local run; CI runs all).
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
engine_install_deps
engine_build
JOBS="${ENGINE_JOBS:-2}"
(cd "$BUILD_DIR" && ctest --output-on-failure -j"$JOBS" "$@")

if [ "${ENGINE_TEST_SANITIZE:-1}" != 0 ]; then
  ASAN_DIR="${ENGINE_ASAN_BUILD_DIR:-$ROOT/build-asan}"
  echo "== the suite under ASan + UBSan ($ASAN_DIR)"
  if [ ! -f "$ASAN_DIR/CMakeCache.txt" ]; then
    cmake -S "$ROOT" -B "$ASAN_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DENGINE_SANITIZE=address,undefined \
      -DENGINE_BUILD_BENCH=OFF
  fi
  cmake --build "$ASAN_DIR" -j"$JOBS"
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  # OpenNI2's driver globals are never freed by the library: tests/lsan.supp names those modules only
  export LSAN_OPTIONS="suppressions=$ROOT/tests/lsan.supp:print_suppressions=0"
  # Leaks are checked everywhere. The lavapipe driver is preloaded for the render tests, so that
  # its module is still mapped when LeakSanitizer runs and its allocations are attributed
  # (../shared/TOOLCHAIN.md section 1); unpreloaded, it reports as an unattributable leak.
  (cd "$ASAN_DIR" && ASAN_OPTIONS=detect_leaks=1 ctest --output-on-failure -j"$JOBS" -LE gpu "$@")
  LVP="$(ls /usr/lib/*/libvulkan_lvp.so 2>/dev/null | head -n1 || true)"
  (cd "$ASAN_DIR" && LD_PRELOAD="$LVP" ASAN_OPTIONS=detect_leaks=1:verify_asan_link_order=0 \
    ctest --output-on-failure -j"$JOBS" -L gpu "$@")
fi

if [ "${ENGINE_TEST_FUZZ:-1}" != 0 ]; then
  echo "== fuzz targets, short runs"
  bash "$ROOT/tools/fuzz.sh"
fi
