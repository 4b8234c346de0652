#!/usr/bin/env bash
# Quick start 2: the same set-up, then the whole test suite with ctest. Exits non-zero on any
# failure. Extra arguments go to ctest (e.g. -L slow, -LE slow, -R Bvh).
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
engine_install_deps
engine_build
cd "$BUILD_DIR"
ctest --output-on-failure -j"${ENGINE_JOBS:-2}" "$@"
