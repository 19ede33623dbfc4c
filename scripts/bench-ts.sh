#!/usr/bin/env bash
# Side-by-side throughput of signts mux/demux/bitrate and of FFmpeg's
# stream copy (ffmpeg -i in.ts -map 0 -c copy out.ts) on the big constant-rate
# file made by ../shared/bench/make-bench-ts.sh. Wall-clock seconds of the
# best of N runs (page cache warm after the first), MB/s = input MB / s.
# Usage: scripts/bench-ts.sh [BUILD_DIR] [SECONDS] [RUNS]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
secs=${2:-60}
runs=${3:-3}
signts=$build/bin/signts
make_ts=$root/../shared/bench/make-bench-ts.sh
[[ -x $signts ]] || { echo "bench-ts: no $signts (build first)" >&2; exit 2; }
[[ -x $make_ts ]] || { echo "bench-ts: no $make_ts" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
echo "making a ${secs} s bench stream..." >&2
"$make_ts" in.ts "$secs"
"$signts" generate -o clip.baf --seconds $((secs > 3 ? secs - 2 : 1)) >/dev/null  # frame 0 is at the first video PTS
"$signts" encode --codec v1 clip.baf -o clip.sgn
"$signts" mux in.ts --motion clip.sgn -o muxed.ts
size=$(stat -c %s in.ts)

best() {  # best wall time of $runs runs of "$@"
  local best_s=
  for ((i = 0; i < runs; i++)); do
    local t0 t1
    t0=$(date +%s.%N)
    "$@" >/dev/null 2>&1
    t1=$(date +%s.%N)
    best_s=$(awk -v a="$t0" -v b="$t1" -v c="${best_s:-1e9}" 'BEGIN { d = b - a; print (d < c ? d : c) }')
  done
  echo "$best_s"
}

row() {  # name seconds
  awk -v n="$1" -v s="$2" -v b="$size" 'BEGIN { printf "%-44s %8.3f s %9.1f MB/s\n", n, s, b / 1e6 / s }'
}

printf "input: %.1f MB, %s s, best of %s runs, %s\n" "$(awk -v b="$size" 'BEGIN{print b/1e6}')" "$secs" "$runs" \
  "$(nproc) cores"
row "ffmpeg -i in.ts -map 0 -c copy out.ts" "$(best ffmpeg -v error -y -i in.ts -map 0 -c copy ff.ts)"
row "signts mux in.ts --motion clip.sgn" "$(best "$signts" mux in.ts --motion clip.sgn -o out.ts)"
row "signts demux muxed.ts --es back.sgn" "$(best "$signts" demux muxed.ts --es back.sgn)"
row "signts bitrate in.ts" "$(best "$signts" bitrate in.ts)"
startup=$(best "$signts" --help)
awk -v s="$startup" 'BEGIN { printf "%-44s %8.3f s   (process start-up, included above)\n", "signts --help", s }'
