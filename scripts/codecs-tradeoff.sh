#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The v2/v3 trade-off table of docs/codecs.md: threshold and code intervals against
# rate and error, on the generator and three real clips (imported at 25 fps).
# Usage: scripts/codecs-tradeoff.sh [BUILD_DIR]
set -euo pipefail
signts="${1:-build}/bin/signts"
data="$(cd "$(dirname "$0")/../.." && pwd)/shared/data/motion"
w=$(mktemp -d)
trap 'rm -rf "$w"' EXIT
"$signts" generate --seconds 60 -o "$w/generator-60s.baf"
"$signts" import -q --fps 25 "$data/slp-pose/mediapipe_long.pose" -o "$w/mediapipe_long.baf"
"$signts" import -q --fps 25 "$data/manipnet/cup1_leftHand.bvh" -o "$w/cup1_leftHand.baf"
"$signts" import -q --fps 25 "$data/cmu-iclone/002_01.bvh" -o "$w/002_01.baf"
echo "| clip | codec | threshold | zero interval | one interval | es kbit/s | orient° max | orient° rms | tip mm max | tip mm p99 |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for clip in generator-60s mediapipe_long cup1_leftHand 002_01; do
  for codec in v2 v3; do
    for s in "0.02 0.1 0.9" "0.02 0.05 0.95" "0.02 0 1" "0.005 0 1" "0.001 0 1" "0 0 1"; do
      set -- $s
      "$signts" eval -q --codec "$codec" --threshold "$1" --zero-interval "$2" --one-interval "$3" --json "$w/$clip.baf" |
        python3 -c "import json,sys; j=json.load(sys.stdin); print(f\"| $clip | $codec | $1 | $2 | $3 | {j['es_kbps_mean']:.1f} | {j['orient_deg_max']:.2f} | {j['orient_deg_rms']:.2f} | {j['tip_mm_max']:.1f} | {j['tip_mm_p99']:.1f} |\")"
    done
  done
done
