#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs every Google Benchmark program (pinned to one core, median of 3) and the
# side-by-side TS throughput comparison with FFmpeg. Figures: docs/benchmarks.md.
# Usage: scripts/bench.sh [BENCH_BUILD_DIR]
set -euo pipefail
build=${1:-build-bench}
pin=""
if command -v taskset >/dev/null && [ "$(nproc)" -gt 1 ]; then pin="taskset -c 1"; fi
lscpu | grep -E 'Model name|^CPU\(s\)' || true
for b in "$build"/bin/signts_*_bench; do
  echo "== $(basename "$b")"
  $pin "$b" --benchmark_min_time=1 --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
done
if [ -x scripts/bench-ts.sh ]; then
  echo "== TS throughput against ffmpeg -c copy"
  bash scripts/bench-ts.sh "$build"
fi
