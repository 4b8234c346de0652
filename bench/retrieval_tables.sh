#!/usr/bin/env bash
# Every retrieval-quality table of docs/BENCHMARKS.md, regenerated from the real data in place.
#   bench/retrieval_tables.sh [--write] [DATA_DIR]
# Prints the tables as markdown; with --write, also replaces the block between the
# `retrieval-tables` markers in docs/BENCHMARKS.md (atomically). Deterministic: fixed seeds, the
# forest is the same for any thread count, and no timing is printed here (timings are in the
# latency sections), so a clean clone reproduces the written figures exactly.
# About 25 minutes on the 2-core development machine (most of it the DTW baseline).
set -euo pipefail
shopt -s inherit_errexit  # a failing mosearch inside $(tables) stops the script (no partial tables written)
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WRITE=0
if [ "${1:-}" = "--write" ]; then WRITE=1; shift; fi
D="${1:-${ENGINE_DATA_DIR:-$ROOT/../shared/data}}"
M="$ROOT/build/bin/mosearch"
[ -x "$M" ] || { echo "retrieval_tables: error: $M not built (run tools/test.sh or cmake --build build)" >&2; exit 1; }
[ -d "$D/cmu_bvh_mb" ] || { echo "retrieval_tables: error: real data not found in $D (give DATA_DIR or ENGINE_DATA_DIR)" >&2; exit 1; }
IN=("$D/cmu_bvh_mb" "$D/cmu_bvh_daz" "$D/cmu_bvh_asfnames" "$D/cmu_bvh_more" "$D/bandai_namco_motion" "$D/deepmimic_motions")
export ENGINE_DATA_DIR="$D"

# the fixed-width table of `mosearch eval` (loso) as markdown, without the timing column
loso_markdown() {
  awk 'NR == 1 { print; print ""; next }
       /^method/ { print "| method | top-1 | top-5 | top-1* | top-5* |"; print "|---|---|---|---|---|"; next }
       /^\*/ { print ""; print; next }
       /^\(/ { next }
       NF >= 6 { n = NF; name = $1; for (i = 2; i <= n - 5; ++i) name = name " " $i;
                 printf "| %s | %s | %s | %s | %s |\n", name, $(n-4), $(n-3), $(n-2), $(n-1) }'
}

tables() {
  echo "### Real Kinect recordings of people (test split: subjects never used to choose settings)"
  echo
  echo "Command: \`build/bin/mosearch eval --protocol real --split test --steps --seeds 3\`"
  echo
  "$M" eval --protocol real --split test --steps --seeds 3 2>/dev/null
  echo
  echo "### The same on the validation split (where the settings were chosen)"
  echo
  echo "Command: \`build/bin/mosearch eval --protocol real --split validation --steps --seeds 3\`"
  echo
  "$M" eval --protocol real --split validation --steps --seeds 3 2>/dev/null | sed -n '1,/^Per class/p' | sed '$d'
  echo
  echo "### Cross-sensor: held-out performers through a sensor model training did not use"
  echo
  echo "Leave one mocap subject out; training copies through the first column's sensor models, the held-out"
  echo "subject's queries through the second's. Real mocap: \`build/bin/mosearch eval --protocol cross-sensor\`"
  echo
  "$M" eval --protocol cross-sensor "${IN[@]}" 2>/dev/null
  echo
  echo "Embedded library (synthetic performers): \`build/bin/mosearch eval --protocol cross-sensor assets/motion\`"
  echo
  "$M" eval --protocol cross-sensor "$ROOT/assets/motion" 2>/dev/null
  echo
  echo "### Time-axis confidence: moves the searcher cannot do, marked at weight 0"
  echo
  echo "Command: \`build/bin/mosearch eval --protocol stand-in\`"
  echo
  "$M" eval --protocol stand-in "${IN[@]}" 2>/dev/null
  echo
  echo "### Leave-one-subject-out on the real mocap (simulated Kinect queries), against kNN and DTW"
  echo
  echo "Command: \`build/bin/mosearch eval <the six data folders>\`"
  echo
  "$M" eval "${IN[@]}" 2>/dev/null | loso_markdown
  echo
  echo "Each step beyond the paper on the same protocol (\`--no-dtw\`, weighted forest, label-ranked unless noted):"
  echo
  echo "| configuration | top-1 | top-5 | top-1* | top-5* |"
  echo "|---|---|---|---|---|"
  for v in "--layout paper --no-mirror --sensor-copies 0" \
           "--layout motion --no-mirror --sensor-copies 0" \
           "--layout motion --sensor-copies 1" \
           "--layout limbs --sensor-copies 1"; do
    "$M" eval "${IN[@]}" --no-dtw $v 2>/dev/null | loso_markdown | sed -n '5p' | sed "s/^| [^|]* |/| \`$v\` |/"
  done
}

OUT="$(tables)"
printf '%s\n' "$OUT"
if [ "$WRITE" = 1 ]; then
  F="$ROOT/docs/BENCHMARKS.md"
  TMP="$(mktemp "$F.XXXXXX")"
  BLOCK="$(mktemp)"
  printf '%s\n' "$OUT" > "$BLOCK"
  awk -v blockfile="$BLOCK" '
    /<!-- retrieval-tables:begin -->/ { print; while ((getline line < blockfile) > 0) print line; skip = 1; next }
    /<!-- retrieval-tables:end -->/ { skip = 0 }
    !skip { print }' "$F" > "$TMP"
  grep -q "retrieval-tables:end" "$TMP" || { rm -f "$TMP"; echo "retrieval_tables: error: $F has no retrieval-tables markers" >&2; exit 1; }
  rm -f "$BLOCK"
  mv "$TMP" "$F"
  echo "wrote $F" >&2
fi
