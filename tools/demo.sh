#!/usr/bin/env bash
# Quick start 1: install what is missing, build (Release, build/), run the main demo on the
# project's own embedded data. Extra arguments go to the demo.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
engine_install_deps
engine_build
cd "$ROOT"
exec "$BUILD_DIR/bin/engine_tour" "$@"
