#!/usr/bin/env bash
# Quick start 1: install what is missing, build (Release, build/), run the main demo on the
# project's own embedded data. Until the rendered retrieval demo (samples/kinect_retrieval) exists,
# this runs the most complete path there is: index the embedded motion library with the
# confidence-weighted forest, then query it with the simulated Kinect captures of a performer the
# index has never seen, and show what comes back. Outputs go to build/demo/.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
engine_install_deps
engine_build
cd "$ROOT"
BIN="$BUILD_DIR/bin"
OUT="$BUILD_DIR/demo"
mkdir -p "$OUT"
echo "== index the embedded library (10 actions x 4 performers)"
"$BIN/mosearch" index assets/motion/clips --out "$OUT/embedded.idx" "$@"
echo
echo "== query with the held-out performer's simulated Kinect captures (last 2 s of each)"
hits=0; total=0
for s in assets/motion/streams/p5_*.csv; do
  expected=$(sed -n 's/^# label: //p' "$s")
  top=$("$BIN/mosearch" query --index "$OUT/embedded.idx" "$s" --top 3 | sed -n '2,4p' | awk '{printf "%s(%s) ", $3, $5}')
  first=$("$BIN/mosearch" query --index "$OUT/embedded.idx" "$s" --top 1 | awk 'NR==2{print $3}')
  total=$((total + 1)); [ "$first" = "$expected" ] && hits=$((hits + 1))
  printf "%-14s -> %s\n" "$expected" "$top"
done
echo "top-1: $hits of $total held-out captures retrieved their action"
echo
echo "== one query in full, as JSON"
"$BIN/mosearch" query --index "$OUT/embedded.idx" assets/motion/streams/p5_wave.csv --json
echo
echo "== the engine loop (samples/engine_tour)"
"$BIN/engine_tour" 120
