#!/usr/bin/env bash
# The floor of signts mux's design, beside cp and signts mux (issue 13): a C
# program that reads a TS in 960 KiB blocks on a second thread (as mux's
# read-ahead does) while the main thread touches every packet's PID byte and
# write()s each block (as mux's main thread does), with WORK microseconds of busy
# work per block standing in for the engine (floor; floor0 without the work).
# floor_posted: the reader thread also writes each block once the main thread is
# done with it (the main thread only works). floor_writer: the main thread reads,
# touches and works, and a writer thread writes. floor_single: one thread reads,
# touches and writes each block, no work and no second thread (the least a tool that
# looks at every packet does; session 20). dd_rw: dd bs=1M, read + write only. Each repetition runs every command once,
# output removed before each run; the table gives the median and min wall ms.
#
# Usage: scripts/bench-ts-floor.sh [--json] [--reps N] [--work US] [--signts BIN] [IN.ts]
#   IN.ts defaults to ${TMPDIR:-/tmp}/signts-bench/bench.ts (scripts/bench-ts.sh makes it),
#   the motion to the v1 clip scripts/bench-ts.sh leaves beside it.
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
json=0 reps=11 work=100 signts="$here/build/bin/signts" input=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --json) json=1 ;;
    --reps) reps=$2; shift ;;
    --work) work=$2; shift ;;
    --signts) signts=$2; shift ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    -*) echo "bench-ts-floor.sh: unknown option $1" >&2; exit 2 ;;
    *) input=$1 ;;
  esac
  shift
done
work_dir=${TMPDIR:-/tmp}/signts-bench
input=${input:-$work_dir/bench.ts}
motion=$work_dir/motion-v1.sgn
[[ -s "$input" ]] || { echo "bench-ts-floor.sh: $input: no such file (run scripts/bench-ts.sh first)" >&2; exit 3; }
[[ -x "$signts" && -s "$motion" ]] || { echo "bench-ts-floor.sh: needs $signts and $motion" >&2; exit 3; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/floor.c" <<'EOF'
#define _GNU_SOURCE
#include <fcntl.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>
#define BLOCK (960 * 1024)
#define SLOTS 16
static char* ring;
static ssize_t len[SLOTS];
static atomic_long filled, worked, written;
static int in, out, posted, writer;
static long work_ns;
static void busy(long ns) {
  struct timespec a, b;
  clock_gettime(CLOCK_MONOTONIC, &a);
  do clock_gettime(CLOCK_MONOTONIC, &b);
  while ((b.tv_sec - a.tv_sec) * 1000000000L + (b.tv_nsec - a.tv_nsec) < ns);
}
static void* write_behind(void* unused) {
  (void)unused;
  for (long w = 0;; w++) {
    while (atomic_load(&worked) <= w) usleep(20);
    const ssize_t n = len[w % SLOTS];
    if (n > 0 && write(out, ring + (w % SLOTS) * BLOCK, n) < 0) exit(1);
    atomic_store(&written, w + 1);
    if (n < BLOCK) return NULL;
  }
}
static void* reader(void* unused) {
  (void)unused;
  long k = 0, w = 0;
  int end = 0;
  for (;;) {
    if (posted)
      for (; w < atomic_load(&worked); atomic_store(&written, ++w))
        if (len[w % SLOTS] > 0 && write(out, ring + (w % SLOTS) * BLOCK, len[w % SLOTS]) < 0) exit(1);
    if (!end && k - atomic_load(posted ? &written : &worked) < SLOTS) {
      ssize_t got = 0, r;
      while (got < BLOCK && (r = read(in, ring + (k % SLOTS) * BLOCK + got, BLOCK - got)) > 0) got += r;
      len[k % SLOTS] = got;
      atomic_store(&filled, ++k);
      end = got < BLOCK;
      continue;
    }
    if (end && (!posted || w == k)) return NULL;
    if (!posted || w == atomic_load(&worked)) usleep(20);
  }
}
int main(int argc, char** argv) {
  in = open(argv[1], O_RDONLY);
  out = open(argv[2], O_WRONLY | O_CREAT | O_TRUNC, 0644);
  work_ns = atol(argv[3]) * 1000;
  posted = argc > 4 && argv[4][0] == 'p';
  writer = argc > 4 && argv[4][0] == 'w';
  if (in < 0 || out < 0) return 2;
  if (argc > 4 && argv[4][0] == 's') {  // single: read, touch, write on this thread
    static char block[BLOCK];
    volatile unsigned sum = 0;
    ssize_t n;
    while ((n = read(in, block, BLOCK)) > 0) {
      for (ssize_t i = 0; i + 188 <= n; i += 188) sum += (unsigned char)block[i + 1];
      if (write(out, block, n) != n) return 1;
    }
    return close(out) != 0;
  }
  ring = mmap(NULL, (size_t)SLOTS * BLOCK, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  madvise(ring, (size_t)SLOTS * BLOCK, MADV_HUGEPAGE);
  pthread_t t;
  pthread_create(&t, NULL, writer ? write_behind : reader, NULL);
  volatile unsigned sum = 0;
  for (long k = 0;; k++) {
    char* p = ring + (k % SLOTS) * BLOCK;
    if (writer) {  // read here, into a slot the writer is done with
      while (k - atomic_load(&written) >= SLOTS) {}
      ssize_t got = 0, r;
      while (got < BLOCK && (r = read(in, p + got, BLOCK - got)) > 0) got += r;
      len[k % SLOTS] = got;
    } else {
      while (atomic_load(&filled) <= k) {}
    }
    const ssize_t n = len[k % SLOTS];
    for (ssize_t i = 0; i + 188 <= n; i += 188) sum += (unsigned char)p[i + 1];
    busy(work_ns);
    if (!posted && !writer && n > 0 && write(out, p, n) < 0) return 1;
    atomic_store(&worked, k + 1);
    if (n < BLOCK) break;
  }
  pthread_join(t, NULL);
  return close(out) != 0;
}
EOF
cc -O2 -o "$tmp/floor" "$tmp/floor.c" -lpthread
out=$tmp/out.ts
names=(cp dd_rw floor_single floor0 floor floor_posted floor_writer mux)
cmds=("cp $input $out" "dd if=$input of=$out bs=1M status=none" "$tmp/floor $input $out 0 single"
      "$tmp/floor $input $out 0" "$tmp/floor $input $out $work"
      "$tmp/floor $input $out $work posted" "$tmp/floor $input $out $work writer"
      "$signts mux $input -q --motion $motion -o $out")
declare -A t
for ((r = 0; r < reps; r++)); do
  for i in "${!names[@]}"; do
    rm -f "$out"
    a=$(date +%s%N); ${cmds[$i]}; b=$(date +%s%N)
    t[${names[$i]}]+="$(( (b - a) / 1000 )) "
  done
done
stat() { tr ' ' '\n' <<<"$1" | grep . | sort -n | awk '{v[NR]=$1} END{printf "%.1f %.1f", v[int((NR+1)/2)]/1000, v[1]/1000}'; }
if [[ $json == 1 ]]; then
  printf '{"input": "%s", "reps": %d, "work_us_per_block": %d, "ms": {' "$input" "$reps" "$work"
  sep=""
  for n in "${names[@]}"; do read -r med mn <<<"$(stat "${t[$n]}")"; printf '%s"%s": {"median": %s, "min": %s}' "$sep" "$n" "$med" "$mn"; sep=", "; done
  echo "}}"
else
  echo "input $input, $reps repetitions, $work us of work per 960 KiB block (floor, floor_posted, floor_writer)"
  printf '%-14s %9s %9s\n' command "median ms" "min ms"
  for n in "${names[@]}"; do read -r med mn <<<"$(stat "${t[$n]}")"; printf '%-14s %9s %9s\n' "$n" "$med" "$mn"; done
fi
