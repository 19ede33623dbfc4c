#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Live mux latency on loopback: a TS played into `signts mux udp://@:P --motion
# udp://:M -o udp://127.0.0.1:Q` in real time (scripts/udp-ts-latency.py), the
# motion from `signts send` (a generated clip), and the delay of every output
# packet against its input packet. Figures go into docs/benchmarks.md.
# Usage: scripts/bench-live-mux.sh [BUILD_DIR] [RUNS] [CODEC] [FILE.ts]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
runs=${2:-3}
codec=${3:-v1}
file=${4:-$root/samples/broadcast_cbr.ts}
bin=$build/bin/signts
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bin" generate -o "$work/clip.baf" --seconds 3 >/dev/null
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq 1 "$runs"); do
  base=$((20000 + RANDOM % 20000))
  p=$base q=$((base + 1)) m=$((base + 2))
  timeout 60 "$bin" mux "udp://@127.0.0.1:$p" --motion "udp://127.0.0.1:$m" -o "udp://127.0.0.1:$q" \
    --udp-timeout 2 --json > "$work/mux.json" 2> "$work/mux.err" &
  mux=$!
  timeout 30 "$bin" send "$work/clip.baf" --to "127.0.0.1:$m" --codec "$codec" --duration 6 -q &
  snd=$!
  timeout 60 /usr/bin/python3 "$root/scripts/udp-ts-latency.py" "$file" "$p" "$q" --timeout 4 > "$work/lat.json"
  wait $mux || echo "mux exit $?"
  wait $snd || true
  /usr/bin/python3 - "$work/lat.json" "$work/mux.json" <<'PY'
import json, sys
l = json.load(open(sys.argv[1])); m = json.load(open(sys.argv[2]))
print(f"delay p50 {l['delay_p50_ms']} ms, p99 {l['delay_p99_ms']} ms, max {l['delay_max_ms']} ms; "
      f"first 0.5 s max {l['start_0_5s_max_ms']} ms; last packet {l['tail_last_packet_ms']} ms; "
      f"burst {l['burst_max_in_5ms']} packets/5 ms (input {l['input_packets_per_5ms']}); "
      f"{l['packets_received']}/{l['packets_sent']} packets, {l['identical_packets']} identical; "
      f"mux: passed {m.get('passed_before_pmt')}, motion packets {m['motion_packets']}, PES {m['pes_count']}, "
      f"packed {m.get('packed_pes')}, ended_by {m['ended_by']}")
PY
done
