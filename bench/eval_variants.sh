#!/usr/bin/env bash
# Retrieval quality of each step beyond the paper, on the real mocap of ../shared/data
# (leave-one-subject-out, simulated-Kinect queries). Prints one table per variant.
# usage: bench/eval_variants.sh [DATA_DIR]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
D="${1:-${ENGINE_DATA_DIR:-$ROOT/../shared/data}}"
M="$ROOT/build/bin/mosearch"
IN=("$D/cmu_bvh_mb" "$D/cmu_bvh_daz" "$D/cmu_bvh_asfnames" "$D/bandai_namco_motion" "$D/deepmimic_motions/motions" "$D/cmu_bvh_more")
for v in "--layout paper --no-mirror --sensor-copies 0" \
         "--layout motion --no-mirror --sensor-copies 0" \
         "--layout motion --no-mirror --sensor-copies 1" \
         "--layout motion --sensor-copies 1" \
         "--layout motion --no-mirror --sensor-copies 3"; do
  echo "== mosearch eval ... $v"
  "$M" eval "${IN[@]}" --no-dtw $v 2>/dev/null
done
