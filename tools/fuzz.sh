#!/usr/bin/env bash
# Fuzzing the importers (docs/RELIABILITY.md, "Fuzzing"): configures and builds the libFuzzer
# targets of tests/fuzz with clang, ASan and UBSan in their own build folder, makes seed corpora
# from ../shared/data and the project's own files, and runs every target.
#
#   tools/fuzz.sh                 CI: every target for a fixed small number of runs (a few seconds each)
#   tools/fuzz.sh --runs N        every target for N runs
#   tools/fuzz.sh --long          the documented long run: 10,000,000 runs per target, two at a time
#   tools/fuzz.sh --max-time S    stop each target after S seconds even if its runs are not done
#   tools/fuzz.sh [...] bvh index only the targets named
#
# Environment: ENGINE_FUZZ_BUILD_DIR (default build-fuzz), ENGINE_DATA_DIR (default ../shared/data;
# a missing folder only skips those seeds), ENGINE_JOBS (build jobs, default 2),
# ENGINE_FUZZ_PARALLEL (targets run at once in --long, default 2).
# Needs the Debian packages clang and libclang-rt-14-dev (libFuzzer and the sanitizer runtimes).
# Exits non-zero when a target crashes, leaks, hangs, runs out of memory or breaks an error-message
# rule; the input that did it is in BUILD/fuzz/artifacts/TARGET/, the log in BUILD/fuzz/logs/
# (BUILD/fuzz/logs-long/ for --long).
# Corpora grow in BUILD/fuzz/corpus/ and are reused by the next run; nothing is written to git.
set -euo pipefail
# The whole script is one block, read before any of it runs: bash reads a script as it goes, so a
# long run would otherwise execute whatever an edit of this file put at its read position.
{
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${ENGINE_FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
DATA="${ENGINE_DATA_DIR:-$ROOT/../shared/data}"
ASSETS="$ROOT/assets"
ALL_TARGETS=(bvh gltf_model gltf_anim deepmimic body_stream utkinect msr3d msrc12 labels body_map index sensor_model oni)

runs=2000
long=0
max_time=0
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --long) long=1; runs=10000000 ;;
    --runs) runs="$2"; shift ;;
    --max-time) max_time="$2"; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1") ;;
  esac
  shift
done
[ ${#targets[@]} -gt 0 ] || targets=("${ALL_TARGETS[@]}")

# ---- build ----------------------------------------------------------------------------------------
if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  cmake -S "$ROOT" -B "$BUILD" -DENGINE_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo
fi
cmake --build "$BUILD" -j"${ENGINE_JOBS:-2}"
FUZZ="$BUILD/fuzz"
LOGS="$FUZZ/logs"
BIN="$BUILD/bin"
if [ "$long" -eq 1 ]; then
  LOGS="$FUZZ/logs-long"  # a short run meanwhile does not overwrite them
  # a long run uses its own copy of the binaries, so a rebuild meanwhile does not touch it
  rm -rf "$FUZZ/bin-long"
  mkdir -p "$FUZZ"  # (a fresh build folder has no fuzz/ yet)
  cp -r "$BIN" "$FUZZ/bin-long"
  BIN="$FUZZ/bin-long"
fi
mkdir -p "$FUZZ/seeds" "$FUZZ/corpus" "$FUZZ/artifacts" "$LOGS"
export ENGINE_ASSETS_DIR="$ASSETS"
# max_malloc_fill_size=0: no filling of every new block (the parsers allocate many small strings;
# filling them halved the runs per second and finds nothing ASan's shadow memory does not)
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0:max_malloc_fill_size=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

# ---- seeds ----------------------------------------------------------------------------------------
# Small valid files: a fuzzer mutating a real file reaches deep into a parser, and a short input
# runs thousands of times a second. Made once per build folder (delete BUILD/fuzz/seeds to redo).
# The first N of sorted lines. awk reads to the end, unlike `head`: with pipefail a `sort | head`
# fails with SIGPIPE (exit 141) whenever sort still writes after head has left (a long listing).
first_sorted() {
  sort | awk -v n="$1" 'NR <= n'
}
have_data() {
  if [ -d "$DATA/$1" ]; then return 0; fi
  echo "fuzz.sh: $DATA/$1 not found: no seeds from it" >&2
  return 1
}
# BVH: the hierarchy and the first three frames.
bvh_seed() {
  awk 'motion && n >= 3 { exit }
       motion { print; n++; next }
       /^[ \t]*Frames:/ { print "Frames: 3"; next }
       /^[ \t]*Frame Time:/ { print; motion = 1; next }
       { print }' "$1" > "$2"
}
make_seeds() {
  local s="$FUZZ/seeds" f i
  rm -rf "$s.tmp"
  mkdir -p "$s.tmp"
  for t in "${ALL_TARGETS[@]}"; do mkdir -p "$s.tmp/$t"; done
  local make_seed="$BIN/fuzz_make_seed"
  ASAN_OPTIONS=detect_leaks=0 "$make_seed" index - "$s.tmp/index/embedded.idx"
  i=0
  for f in "$ASSETS"/motion/clips/*.bvh; do bvh_seed "$f" "$s.tmp/bvh/embedded_$(basename "$f")"; done
  for d in cmu_bvh_mb cmu_bvh_daz cmu_bvh_asfnames cmu_bvh_more bandai_namco_motion; do
    have_data "$d" || continue
    # a few of each source (their quirks differ by source, not by file)
    find "$DATA/$d" -name '*.bvh' | first_sorted 4 | while read -r f; do bvh_seed "$f" "$s.tmp/bvh/${d}_$(basename "$f")"; done
  done
  ASAN_OPTIONS=detect_leaks=0 "$make_seed" gltf "$ASSETS/characters/humanoid.glb" "$s.tmp/gltf_model/humanoid.glb"
  for d in gltf_asset_generator_skins gltf_khronos_samples gltf_humanoids; do
    have_data "$d" || continue
    find "$DATA/$d" \( -name '*.gltf' -o -name '*.glb' -o -name '*.vrm' \) | sort | while read -r f; do
      ASAN_OPTIONS=detect_leaks=0 "$make_seed" gltf "$f" "$s.tmp/gltf_model/${d}_$((i++))_$(basename "${f%.*}").glb" ||
        echo "fuzz.sh: no seed from $f" >&2
    done
  done
  # a GLB cut short by max_len loses its BIN chunk: only whole files are seeds
  find "$s.tmp/gltf_model" -type f -size +128k -print -delete | sed 's/^/fuzz.sh: seed over 128 KiB left out: /' >&2
  cp "$s.tmp"/gltf_model/* "$s.tmp/gltf_anim/"
  if have_data deepmimic_motions; then
    find "$DATA/deepmimic_motions/motions" -name '*.txt' | first_sorted 6 | while read -r f; do
      ASAN_OPTIONS=detect_leaks=0 "$make_seed" deepmimic "$f" "$s.tmp/deepmimic/$(basename "$f")"
    done
    # CHARACTER NUL MOTION: both files fuzzed
    f="$(find "$s.tmp/deepmimic" -name '*.txt' | first_sorted 1)"
    { cat "$DATA/deepmimic_motions/characters/humanoid3d.txt"; printf '\0'; cat "$f"; } > "$s.tmp/deepmimic/character_and_motion"
  fi
  printf '{"Frames": [[0.5, 0, 1, 0, 1, 0, 0, 0%s], [0, 0, 1, 0, 1, 0, 0, 0%s]]}' \
    "$(printf ', 1, 0, 0, 0%.0s' 1 2 3 4 5 6 7 8; printf ', 0.5%.0s' 1 2 3 4)" \
    "$(printf ', 1, 0, 0, 0%.0s' 1 2 3 4 5 6 7 8; printf ', 0.5%.0s' 1 2 3 4)" > "$s.tmp/deepmimic/built_in_character"
  for f in "$ASSETS"/motion/streams/*.csv; do
    [ "$(basename "$f")" = labels.csv ] && continue
    head -n 20 "$f" > "$s.tmp/body_stream/$(basename "$f")"
  done
  if have_data utkinect_action3d; then
    find "$DATA/utkinect_action3d/joints" -name '*.txt' | first_sorted 3 | while read -r f; do
      head -n 12 "$f" > "$s.tmp/utkinect/$(basename "$f")"
    done
  fi
  if have_data msr_action3d; then
    find "$DATA/msr_action3d" -name '*skeleton3D.txt' | first_sorted 3 | while read -r f; do
      head -n 60 "$f" > "$s.tmp/msr3d/$(basename "$f")"
    done
  fi
  if have_data msrc12_kinect_gestures; then
    find "$DATA/msrc12_kinect_gestures/data" -name '*.csv' | first_sorted 3 | while read -r f; do
      head -n 6 "$f" > "$s.tmp/msrc12/$(basename "$f")"
      if [ -f "${f%.csv}.tagstream" ]; then
        { head -n 6 "$f"; printf '\0'; head -n 5 "${f%.csv}.tagstream"; } > "$s.tmp/msrc12/$(basename "${f%.csv}")_with_tags"
      fi
    done
  fi
  head -n 20 "$ASSETS/motion/labels.csv" > "$s.tmp/labels/embedded_labels.csv"
  for f in "$DATA"/*/labels.csv; do
    [ -f "$f" ] || continue
    head -n 20 "$f" > "$s.tmp/labels/$(basename "$(dirname "$f")")_labels.csv"
  done
  # body maps: a full explicit map (a leading '#' line: byte 0 even, no automatic base) and a
  # partial one over the automatic mapping (leading ' ': byte 0 odd)
  printf '#full map of the embedded library skeleton\nhead = Head 0 0.1 0\nneck = Neck\ntorso = Spine1\nleft_shoulder = LeftArm\nright_shoulder = RightArm\nleft_elbow = LeftForeArm\nright_elbow = RightForeArm\nleft_hand = LeftHand\nright_hand = RightHand\nleft_hip = LeftUpLeg\nright_hip = RightUpLeg\nleft_knee = LeftLeg\nright_knee = RightLeg\nleft_foot = LeftFoot\nright_foot = RightFoot\n' > "$s.tmp/body_map/full.map"
  printf ' # over the automatic mapping\nhead = Neck 0 0.2 0\r\ntorso = Spine\n' > "$s.tmp/body_map/partial.map"
  # the shipped sensor models (fitted from the real recordings)
  for f in "$ASSETS"/sensors/*.sensor; do [ -f "$f" ] && cp "$f" "$s.tmp/sensor_model/"; done
  # OpenNI recordings: the header and the first whole records within 64 KiB
  if have_data openni_oni; then
    find "$DATA/openni_oni" -name '*.oni' | first_sorted 2 | while read -r f; do
      ASAN_OPTIONS=detect_leaks=0 "$make_seed" oni "$f" "$s.tmp/oni/$(basename "$f")" || echo "fuzz.sh: no seed from $f" >&2
    done
  fi
  rm -rf "$s"
  mv "$s.tmp" "$s"
}
# (made again when a target has none: a build folder from before that target existed)
have_seeds=1
for t in "${ALL_TARGETS[@]}"; do [ -d "$FUZZ/seeds/$t" ] || have_seeds=0; done
[ "$have_seeds" -eq 1 ] || make_seeds

# ---- run --------------------------------------------------------------------------------------------
# Inputs are kept short (max_len): real headers and a few frames fit, and a target runs thousands
# of times a second instead of tens.
max_len() {
  case "$1" in
    gltf_model|gltf_anim|index) echo 131072 ;;
    oni) echo 65536 ;;
    bvh|deepmimic) echo 8192 ;;
    *) echo 4096 ;;
  esac
}
run_target() {
  local t="$1" log="$LOGS/$1.log" rc=0
  mkdir -p "$FUZZ/corpus/$t" "$FUZZ/artifacts/$t"
  # a short run (CI) is reproducible: the same seed, the same inputs tried; a long run explores
  local seed=0
  [ "${long:-1}" -eq 0 ] && seed=1
  "$BIN/${t}_fuzz" -seed="$seed" -runs="$runs" -max_total_time="$max_time" -max_len="$(max_len "$t")" -timeout=60 -rss_limit_mb=2560 \
    -print_final_stats=1 -artifact_prefix="$FUZZ/artifacts/$t/" \
    "$FUZZ/corpus/$t" "$FUZZ/seeds/$t" > "$log" 2>&1 || rc=$?
  local execs speed
  execs="$(grep -o 'stat::number_of_executed_units:[[:space:]]*[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')"
  speed="$(grep -o 'stat::average_exec_per_sec:[[:space:]]*[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')"
  if [ "$rc" -eq 0 ]; then
    printf '%-12s ok     %10s runs %8s/s\n' "$t" "$execs" "$speed"
  else
    printf '%-12s FAILED (exit %s) after %s runs: see %s and %s\n' "$t" "$rc" "$execs" "$log" "$FUZZ/artifacts/$t/"
    grep -m 3 -E 'ERROR: |runtime error|fuzz check failed|SUMMARY' "$log" | sed 's/^/    /' || true
  fi
  return "$rc"
}
export -f run_target max_len
export FUZZ LOGS BIN runs max_time

echo "fuzz.sh: ${#targets[@]} targets, $runs runs each$([ "$max_time" -gt 0 ] && echo " or $max_time s") (logs in $LOGS)"
status=0
if [ "$long" -eq 1 ]; then
  printf '%s\n' "${targets[@]}" | xargs -P "${ENGINE_FUZZ_PARALLEL:-2}" -I{} bash -c 'run_target "$@"' _ {} || status=1
else
  for t in "${targets[@]}"; do run_target "$t" || status=1; done
fi
exit "$status"
}
