#!/usr/bin/env bash
# Quick start 1: install what is missing, build (Release, build/), run the main demo on the
# project's own embedded data. Until the retrieval demo (samples/kinect_retrieval) exists, this runs
# the most complete pieces there are: the engine loop, then the motion-data path on the embedded
# library (import a clip, map it to the 15-joint body, simulate a Kinect capture of it, and read a
# held-out performer's stream back). Outputs go to build/demo/.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
engine_install_deps
engine_build
cd "$ROOT"
BIN="$BUILD_DIR/bin"
OUT="$BUILD_DIR/demo"
mkdir -p "$OUT"
echo "== engine loop (samples/engine_tour)"
"$BIN/engine_tour" "$@"
echo
echo "== an embedded clip, its 15-joint mapping and standing height"
"$BIN/mosearch" inspect assets/motion/clips/p2_walk.bvh
echo
echo "== what a Kinect v1 would have recorded of it (seeded), and the held-out performer's kick"
"$BIN/mosearch" simulate assets/motion/clips/p2_walk.bvh --out "$OUT/p2_walk_kinect.csv" --seed 7
"$BIN/mosearch" convert assets/motion/clips/p3_kick.bvh --out "$OUT/p3_kick_clean.csv"
grep -c -v '^#' assets/motion/streams/p5_kick.csv | xargs -I{} echo "assets/motion/streams/p5_kick.csv: {} lines (header + frames)"
