#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Real-time playout (--realtime) on loopback: how long a file takes to play
# out, and the arrival jitter of its PCR packets against the PCR
# (scripts/udp-pcr-jitter.py). Figures go into docs/benchmarks.md.
# Usage: [RUNS=N] [FIFO_RUNS=N] [BASE_BIN=PATH BASE_RUNS=N] scripts/bench-realtime.sh [BUILD_DIR] [FILE.ts...]
#   RUNS: passes as an ordinary process (default 1); FIFO_RUNS: passes with
#   --realtime-fifo 10 (SCHED_FIFO where permitted; default 1); BASE_BIN: another
#   signts binary run BASE_RUNS times in the same loop, for a side-by-side figure.
#   default files: a 10 s 16 Mbit/s TS made by ../shared/bench/make-bench-ts.sh
#   (when ffmpeg is there) and samples/broadcast_cbr.ts (5 s, 1.2 Mbit/s).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
shift || true
bin=$build/bin/signts
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
files=("$@")
if [ ${#files[@]} -eq 0 ]; then
  maker=$root/../shared/bench/make-bench-ts.sh
  if [ -x "$maker" ] && command -v ffmpeg >/dev/null; then
    "$maker" "$work/bench10.ts" 10
    files+=("$work/bench10.ts")
  fi
  files+=("$root/samples/broadcast_cbr.ts")
fi
port=$((20000 + RANDOM % 20000))
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load $(cut -d' ' -f1-3 /proc/loadavg)"
# Each file as an ordinary process, and with --realtime-fifo (SCHED_FIFO where
# the system allows it), which shows what is the code and what is the
# scheduler of a loaded machine.
runs=${RUNS:-1}
fifo_runs=${FIFO_RUNS:-1}
base_runs=${BASE_RUNS:-0}
plan=()
for r in $(seq 1 "$runs"); do
  plan+=("new|")
  if [ "$r" -le "$base_runs" ] && [ -n "${BASE_BIN:-}" ]; then plan+=("base|"); fi
done
for r in $(seq 1 "$fifo_runs"); do plan+=("new|--realtime-fifo 10"); done
for f in "${files[@]}"; do
for entry in "${plan[@]}"; do
  which=${entry%%|*}
  prefix=${entry#*|}
  exe=$bin
  [ "$which" = base ] && exe=$BASE_BIN
  timeout 120 /usr/bin/python3 "$root/scripts/udp-pcr-jitter.py" "$port" --timeout 2 > "$work/jitter.json" &
  rx=$!
  sleep 0.3
  t0=$(date +%s.%N)
  timeout 120 "$exe" relay "$f" --realtime $prefix -o "udp://127.0.0.1:$port" --json > "$work/relay.json"
  t1=$(date +%s.%N)
  wait $rx
  echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
  /usr/bin/python3 - "$f" "$t0" "$t1" "$work/relay.json" "$work/jitter.json" "$which $prefix" <<'PY'
import json, sys, os
f, t0, t1, relay, jitter = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4], sys.argv[5]
r = json.load(open(relay)); j = json.load(open(jitter))
paced = r["realtime"]["paced_s"]; wall = t1 - t0
print(f"{os.path.basename(f)} [{sys.argv[6].strip()}{', ' + r['realtime'].get('scheduling', '') if r['realtime'].get('scheduling') else ''}]: PCR span {paced:.3f} s, relay process {wall:.3f} s "
      f"({100 * (wall - paced) / paced:+.2f} %), arrivals span {j['arrival_span_s']:.3f} s "
      f"({j['rate_error_percent']:+.3f} % of the PCR span); PCR packets {j['pcr_packets']}, "
      f"jitter max {j['jitter_max_ms']} ms, p99 {j['jitter_p99_ms']} ms, p50 {j['jitter_p50_ms']} ms, "
      f"peak-to-peak {j['jitter_peak_to_peak_ms']} ms (receiver user space: max {j['user_jitter_max_ms']} ms, "
      f"p99 {j['user_jitter_p99_ms']} ms); datagrams {j['datagrams']}, "
      f"late groups {r['realtime']['late_groups']} (max {1000 * r['realtime']['max_late_s']:.2f} ms), "
      f"catch-up groups {r['realtime'].get('catchup_groups', '-')}")
PY
done
done
