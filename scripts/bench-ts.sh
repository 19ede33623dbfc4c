#!/usr/bin/env bash
# Side-by-side wall times of whole processes on one large TS (issue 13):
# cp, cat, dd_rw and dd (the copy floors: cp, and cat since coreutils 9, copy
# inside the kernel with copy_file_range; dd_rw, `dd bs=1M if=IN of=OUT`, through
# user space with read + write; dd reads only), signts mux
# (default --copy-path auto; mux_copy: --copy-path on, untouched packets copied in
# the kernel; mux_block: --copy-path off, every byte through user space) / demux / bitrate, and
# ffmpeg -c copy. A signts with --read-ahead (decision 0015) also runs mux_ra (--copy-path off
# --read-ahead on), and demux and bitrate with --read-ahead on (*_ra) and off (*_plain);
# mux_copy and mux_block then run with --read-ahead off. Each repetition runs every
# tool once, in turn, so that a busy spell of the machine hits all of them; the
# table gives the median (and min) over the repetitions, the ratios the goals are
# stated in, and the peak memory of signts mux.
#
# Usage: scripts/bench-ts.sh [--json] [--reps N] [--signts BIN] [--motion FILE] [BUILD_DIR] [IN.ts]
#   IN.ts defaults to /tmp/signts-bench/bench.ts, made with
#   ../shared/bench/make-bench-ts.sh when missing (about 120 MB; never in the repo).
#   --motion defaults to a generated 55 s clip encoded with v1.
#   How fast cp and dd read IN.ts depends on how it came into the page cache:
#   give a fresh copy too (cp bench.ts /tmp/b.ts; scripts/bench-ts.sh build
#   /tmp/b.ts) to see both states (docs/benchmarks.md, session 8).
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
json=0
reps=7
signts="$here/build/bin/signts"
motion=""
input=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --json) json=1 ;;
    --reps) reps=$2; shift ;;
    --signts) signts=$2; shift ;;
    --motion) motion=$2; shift ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    -*) echo "bench-ts.sh: unknown option $1" >&2; exit 2 ;;
    *) if [[ -d "$1" ]]; then signts="$1/bin/signts"; else input=$1; fi ;;  # a build folder (scripts/bench.sh)
  esac
  shift
done
[[ -x "$signts" ]] || { echo "bench-ts.sh: no signts at $signts (build first)" >&2; exit 2; }
work=${TMPDIR:-/tmp}/signts-bench
mkdir -p "$work"
if [[ -z "$input" ]]; then
  input="$work/bench.ts"
  if [[ ! -s "$input" ]]; then
    maker="$here/../shared/bench/make-bench-ts.sh"
    [[ -f "$maker" ]] || maker=/work/shared/bench/make-bench-ts.sh
    echo "bench-ts.sh: making $input with $maker ..." >&2
    bash "$maker" "$input"
  fi
fi
[[ -s "$input" ]] || { echo "bench-ts.sh: $input: no such file" >&2; exit 3; }
if [[ -z "$motion" ]]; then
  motion="$work/motion-v1.sgn"
  if [[ ! -s "$motion" ]]; then
    "$signts" generate -q -s 55 -o "$work/motion.baf"
    "$signts" encode -q "$work/motion.baf" --codec v1 -o "$motion"
  fi
fi
have_ffmpeg=0
have_copy=0  # a signts with the copy path (decision 0011) also runs with it on and off
"$signts" mux --help 2>&1 | grep -q -- --copy-path && have_copy=1
have_ra=0  # a signts with --read-ahead (decision 0015)
"$signts" mux --help 2>&1 | grep -q -- --read-ahead && have_ra=1
ra_off=()
((have_ra)) && ra_off=(--read-ahead off)
command -v ffmpeg > /dev/null && have_ffmpeg=1

now_ns() { date +%s%N; }
# run NAME CMD...: appends "NAME seconds" to $work/times
run() {
  local name=$1
  shift
  local t0 t1
  t0=$(now_ns)
  "$@" > /dev/null 2>&1 || { echo "bench-ts.sh: $name failed: $*" >&2; exit 1; }
  t1=$(now_ns)
  echo "$name $(( (t1 - t0) / 1000 ))" >> "$work/times"
}

: > "$work/times"
muxed="$work/muxed.ts"
"$signts" mux -q "$input" --motion "$motion" -o "$muxed"  # warm the page cache and make the demux input
# Every output is removed before its run (outside the timing): writing over an
# existing file makes ext4 flush the new data on close/rename (auto_da_alloc),
# a cost of the file system, not of the tool.
outs=("$work/copy.ts" "$work/mux-out.ts" "$work/ffmpeg-copy.ts" "$work/demux.sgn")
for ((r = 0; r < reps; ++r)); do
  rm -f "${outs[@]}"
  run cp cp "$input" "$work/copy.ts"
  run dd dd if="$input" of=/dev/null bs=1M
  rm -f "$work/copy.ts"
  run cat sh -c 'cat "$1" > "$2"' sh "$input" "$work/copy.ts"
  rm -f "$work/copy.ts"
  run dd_rw dd if="$input" of="$work/copy.ts" bs=1M
  run mux "$signts" mux -q "$input" --motion "$motion" -o "$work/mux-out.ts"
  if ((have_copy)); then  # decision 0011: the copy path and the block path, forced
    rm -f "$work/mux-out.ts"
    run mux_copy "$signts" mux -q --copy-path on "${ra_off[@]}" "$input" --motion "$motion" -o "$work/mux-out.ts"
    rm -f "$work/mux-out.ts"
    run mux_block "$signts" mux -q --copy-path off "${ra_off[@]}" "$input" --motion "$motion" -o "$work/mux-out.ts"
  fi
  if ((have_ra)); then
    rm -f "$work/mux-out.ts"
    run mux_ra "$signts" mux -q --copy-path off --read-ahead on "$input" --motion "$motion" -o "$work/mux-out.ts"
  fi
  run demux "$signts" demux -q "$muxed" --es "$work/demux.sgn"
  run bitrate "$signts" bitrate -q "$muxed"
  if ((have_ra)); then
    run demux_ra "$signts" demux -q --read-ahead on "$muxed" --es "$work/demux.sgn"
    run demux_plain "$signts" demux -q --read-ahead off "$muxed" --es "$work/demux.sgn"
    run bitrate_ra "$signts" bitrate -q --read-ahead on "$muxed"
    run bitrate_plain "$signts" bitrate -q --read-ahead off "$muxed"
  fi
  if ((have_ffmpeg)); then
    run ffmpeg_copy ffmpeg -v error -y -i "$input" -map 0 -c copy -f mpegts "$work/ffmpeg-copy.ts"
  fi
done
mux_rss_kb=$(/usr/bin/time -f %M "$signts" mux -q "$input" --motion "$motion" -o "$work/mux-out.ts" 2>&1 >/dev/null | tail -1)
rm -f "$work/copy.ts" "$work/mux-out.ts" "$work/ffmpeg-copy.ts"

size=$(stat -L -c %s "$input")
cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
cores=$(nproc)
load=$(cut -d' ' -f1-3 /proc/loadavg)
awk -v json="$json" -v size="$size" -v reps="$reps" -v cpu="$cpu" -v cores="$cores" -v load="$load" \
    -v rss="$mux_rss_kb" -v input="$input" '
  { t[$1] = t[$1] " " $2; n[$1]++ }
  function median(name,   a, k, i, j, x) {
    k = split(substr(t[name], 2), a, " ")
    for (i = 2; i <= k; i++) { x = a[i]; for (j = i - 1; j >= 1 && a[j] > x; j--) a[j + 1] = a[j]; a[j + 1] = x }
    mn[name] = a[1] / 1e6
    return (k % 2 ? a[(k + 1) / 2] : (a[k / 2] + a[k / 2 + 1]) / 2) / 1e6
  }
  END {
    no = split("cp cat dd_rw dd mux mux_copy mux_block mux_ra demux demux_ra demux_plain bitrate bitrate_ra bitrate_plain ffmpeg_copy", order, " ")
    for (i = 1; i <= no; i++) if (order[i] in n) med[order[i]] = median(order[i])
    r_mux = med["mux"] / med["cp"]; r_dm = med["demux"] / med["dd"]; r_br = med["bitrate"] / med["dd"]
    if (json) {
      printf "{\"input\":\"%s\",\"bytes\":%d,\"repetitions\":%d,\"cpu\":\"%s\",\"cores\":%d,\"load\":\"%s\",\"tools\":{", input, size, reps, cpu, cores, load
      sep = ""
      for (i = 1; i <= no; i++) if (order[i] in med) {
        printf "%s\"%s\":{\"median_s\":%.4f,\"min_s\":%.4f,\"mb_per_s\":%.1f}", sep, order[i], med[order[i]], mn[order[i]], size / 1e6 / med[order[i]]
        sep = ","
      }
      printf "},\"mux_over_cat\":%.3f,\"mux_over_dd_rw\":%.3f,\"mux_over_cp\":%.3f,\"demux_over_dd\":%.3f,\"bitrate_over_dd\":%.3f,\"mux_peak_rss_kb\":%d", med["mux"] / med["cat"], med["mux"] / med["dd_rw"], r_mux, r_dm, r_br, rss
      if ("ffmpeg_copy" in med) printf ",\"mux_over_ffmpeg_copy\":%.3f", med["mux"] / med["ffmpeg_copy"]
      printf "}\n"
      exit
    }
    printf "input %s (%.1f MB), %d repetitions, %s, %d cores, load %s\n", input, size / 1e6, reps, cpu, cores, load
    printf "%-13s %10s %10s %10s\n", "tool", "median s", "min s", "MB/s"
    for (i = 1; i <= no; i++) if (order[i] in med)
      printf "%-13s %10.3f %10.3f %10.1f\n", order[i], med[order[i]], mn[order[i]], size / 1e6 / med[order[i]]
    printf "mux / cp          %.2f  (goal <= 1.4)\n", r_mux
    printf "mux / cat         %.2f  (cat: coreutils 9 copies inside the kernel too, copy_file_range)\n", med["mux"] / med["cat"]
    printf "mux / dd_rw       %.2f  (dd bs=1M: read() + write(), the floor of a tool that looks at every byte)\n", med["mux"] / med["dd_rw"]
    if ("mux_copy" in med) printf "mux_copy / cp     %.2f  (--copy-path on: copy_file_range from a writer thread)\n", med["mux_copy"] / med["cp"]
    if ("mux_block" in med) printf "mux_block / cp    %.2f  (--copy-path off: every byte through user space)\n", med["mux_block"] / med["cp"]
    if ("mux_ra" in med) printf "mux_ra / cp       %.2f  (--copy-path off --read-ahead on: the read in a thread)\n", med["mux_ra"] / med["cp"]
    printf "demux / dd        %.2f  (goal <= 1.5)\n", r_dm
    if ("demux_ra" in med) printf "demux_ra / dd     %.2f  demux_plain / dd %.2f  (--read-ahead on / off)\n", med["demux_ra"] / med["dd"], med["demux_plain"] / med["dd"]
    printf "bitrate / dd      %.2f  (goal <= 1.5)\n", r_br
    if ("bitrate_ra" in med) printf "bitrate_ra / dd   %.2f  bitrate_plain / dd %.2f  (--read-ahead on / off)\n", med["bitrate_ra"] / med["dd"], med["bitrate_plain"] / med["dd"]
    if ("ffmpeg_copy" in med) printf "mux / ffmpeg copy %.2f\n", med["mux"] / med["ffmpeg_copy"]
    printf "mux peak RSS      %.1f MB (goal < 32)\n", rss / 1024
  }' "$work/times"
