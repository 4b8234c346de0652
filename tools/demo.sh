#!/usr/bin/env bash
# Quick start 1: install what is missing, build (Release, build/), run the main demo on the
# project's own embedded data: samples/kinect_retrieval, headless. The held-out performer's
# simulated Kinect captures replay into capture windows; each window queries the index of the
# embedded library; the default character plays the retrieved clip, blended in. Output:
# build/demo/kinect_retrieval/ (PNG frames, kinect_retrieval.mp4, contact_sheet.png, results.json).
# With a display, `build/bin/kinect_retrieval` runs in a window (space: capture, hold L: low
# confidence, 1-5: pick a result). Extra arguments go to the demo.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
engine_install_deps
engine_build
cd "$ROOT"
OUT="$BUILD_DIR/demo/kinect_retrieval"
mkdir -p "$OUT"
exec "$BUILD_DIR/bin/kinect_retrieval" --headless --out "$OUT" "$@"
