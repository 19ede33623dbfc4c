#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Regenerates the figures of docs/codecs.md: imports every real clip in
# ../shared/data/motion at 25 fps, adds the generator, and runs
# `signts eval --json` with each codec. Prints Markdown tables on stdout.
# Usage: [CODECS="v4"] scripts/codecs-table.sh [BUILD_DIR] [EXTRA EVAL OPTIONS...]
# CODECS: the codecs to run (default all four, "v1 v2 v3 v4").
set -euo pipefail
build=${1:-build}
shift || true
signts="$build/bin/signts"
codecs=${CODECS:-v1 v2 v3 v4}
shared="$(cd "$(dirname "$0")/../.." && pwd)/shared/data/motion"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

clips=()
"$signts" generate --seconds 60 -o "$work/generator-60s.baf"
clips+=("$work/generator-60s.baf")
while IFS= read -r f; do
  name=$(basename "$f"); name=${name%.*}
  if "$signts" import -q --fps 25 "$f" -o "$work/$name.baf" 2>"$work/err"; then
    clips+=("$work/$name.baf")
  else
    echo "import failed: $f: $(cat "$work/err")" >&2
  fi
done < <(find "$shared" -type f \( -name '*.bvh' -o -name '*.pose' -o -name '*.json' \) | sort)

for c in "${clips[@]}"; do
  n=$(basename "$c" .baf)
  for codec in $codecs; do
    "$signts" eval -q --codec "$codec" "$@" --json "$c" > "$work/$n.$codec.json"
    # TS rate as `signts mux` carries it (v4: packed PES, 120 ms)
    "$signts" bitrate -q --stream "$c" --codec "$codec" --json > "$work/$n.$codec.ts.json"
  done
done

CODECS="$codecs" python3 - "$work" "${clips[@]}" <<'PY'
import json, os, sys
work, clips = sys.argv[1], sys.argv[2:]
print("| clip | frames | codec | es kbit/s mean | with headers | TS kbit/s | peak | orient° max | orient° rms | tip mm max | tip mm p99 | shell mm max | shell mm p99 | face mm max | enc µs/f | dec µs/f |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for c in clips:
    name = os.path.basename(c)[:-4]
    for codec in os.environ["CODECS"].split():
        j = json.load(open(f"{work}/{name}.{codec}.json"))
        t = json.load(open(f"{work}/{name}.{codec}.ts.json"))
        print(f"| {name} | {j['frames']} | {codec} | {j['es_kbps_mean']:.1f} | {j['es_kbps_total_mean']:.1f} | {t['ts_kbps']:.1f} | {j['es_kbps_peak']:.1f} | "
              f"{j['orient_deg_max']:.2f} | {j['orient_deg_rms']:.2f} | {j['tip_mm_max']:.1f} | {j['tip_mm_p99']:.1f} | "
              f"{j['shell_mm_max']:.1f} | {j['shell_mm_p99']:.1f} | {j['face_mm_max']:.1f} | "
              f"{j['encode_us_per_frame']:.1f} | {j['decode_us_per_frame']:.1f} |")
PY
