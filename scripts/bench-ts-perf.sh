#!/usr/bin/env bash
# The processes of scripts/bench-ts.sh timed by `perf stat` instead of `date`
# (which adds some 8 ms of fork and exec to every figure): each round runs every
# command once under `perf stat -e task-clock` (any output removed before, outside
# the timing), and the table gives the median wall time ("seconds time elapsed")
# and CPU time (task-clock, all threads) over the rounds, in ms. With --base BIN,
# the bitrate, demux and mux of another signts run in the same rounds. The read-ahead
# (decision 0015) and copy path (decision 0011) variants run when the binary has them.
#
# Usage: scripts/bench-ts-perf.sh [--reps N] [--base BIN] [BUILD_DIR]
#   Uses the input, motion and muxed.ts that scripts/bench-ts.sh leaves in
#   ${TMPDIR:-/tmp}/signts-bench (run it first).
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
reps=15
signts="$here/build/bin/signts"
base=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --reps) reps=$2; shift ;;
    --base) base=$2; shift ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    -*) echo "bench-ts-perf.sh: unknown option $1" >&2; exit 2 ;;
    *) signts="$1/bin/signts" ;;
  esac
  shift
done
work=${TMPDIR:-/tmp}/signts-bench
in=$work/bench.ts motion=$work/motion-v1.sgn muxed=$work/muxed.ts out=$work/perf-out.ts
for f in "$in" "$motion" "$muxed"; do
  [[ -s "$f" ]] || { echo "bench-ts-perf.sh: $f missing (run scripts/bench-ts.sh first)" >&2; exit 3; }
done
command -v perf > /dev/null || { echo "bench-ts-perf.sh: no perf" >&2; exit 3; }

# dd of both files: bench-ts.sh states the goals against dd of the input, but demux
# and bitrate read muxed.ts, which signts wrote and the page cache serves faster.
cmds=("dd if=$in of=/dev/null bs=1M" "dd if=$muxed of=/dev/null bs=1M" "cp $in $out")
names=(dd dd_muxed cp)
add() { names+=("$1"); cmds+=("$2"); }
variants() {  # variants LABEL BIN
  local b=$2 ra=0 cp=0
  "$b" mux --help 2>&1 | grep -q -- --read-ahead && ra=1
  "$b" mux --help 2>&1 | grep -q -- --copy-path && cp=1
  add "$1:bitrate" "$b bitrate -q $muxed"
  add "$1:demux" "$b demux -q $muxed --es $work/perf-demux.sgn"
  if ((ra)); then
    add "$1:bitrate_plain" "$b bitrate -q $muxed --read-ahead off"
    add "$1:demux_plain" "$b demux -q $muxed --es $work/perf-demux.sgn --read-ahead off"
  fi
  add "$1:mux" "$b mux -q $in --motion $motion -o $out"
  if ((cp)); then
    local off=""
    ((ra)) && off=" --read-ahead off"
    add "$1:mux_copy" "$b mux -q $in --motion $motion -o $out --copy-path on$off"
    add "$1:mux_block" "$b mux -q $in --motion $motion -o $out --copy-path off$off"
  fi
  ((ra)) && add "$1:mux_ra" "$b mux -q $in --motion $motion -o $out --copy-path off --read-ahead on"
  return 0
}
variants signts "$signts"
[[ -n "$base" ]] && variants base "$base"

res=$(mktemp -d)
trap 'rm -rf "$res" "$out" "$work/perf-demux.sgn"' EXIT
load0=$(cut -d' ' -f1-3 /proc/loadavg)
for ((r = 0; r < reps; ++r)); do
  for i in "${!cmds[@]}"; do
    rm -f "$out"
    # shellcheck disable=SC2086  # the command is split on purpose
    perf stat -e task-clock ${cmds[$i]} 2>&1 > /dev/null |
      awk '/task-clock/ {c = $1} /seconds time elapsed/ {w = $1 * 1000} END {printf "%.2f %.2f\n", w, c}' >> "$res/$i"
  done
done
load1=$(cut -d' ' -f1-3 /proc/loadavg)
echo "perf stat, $reps rounds, $(nproc) cores, load $load0 before, $load1 after"
printf "%-20s %10s %10s\n" "command" "wall ms" "CPU ms"
med() { sort -n | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}'; }
for i in "${!cmds[@]}"; do
  printf "%-20s %10s %10s\n" "${names[$i]}" "$(cut -d' ' -f1 "$res/$i" | med)" "$(cut -d' ' -f2 "$res/$i" | med)"
done
