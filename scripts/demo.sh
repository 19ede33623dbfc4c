#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# make demo: from a fresh Debian 12 machine to the main job on the bundled samples.
# Installs what is missing, configures, builds, then: real signing keypoints onto
# the avatar, the seed document's codecs measured, the motion injected into a
# broadcast TS, the budget verified and charted, the signer extracted and rendered
# from the TS again.
#
# One line per step with its time; everything the steps print (apt and dpkg,
# cmake, ninja, the tools) goes to out/demo/demo.log. On a failure the last lines
# of that log are shown with its path.
#
# Usage: scripts/demo.sh [BUILD_DIR]   (env: JOBS, WERROR, CMAKE_ARGS, SIGNTS_DEMO_SKIP_BUILD=1)
set -uo pipefail
build=${1:-build}
out=out/demo
log=$out/demo.log
signts="$build/bin/signts"
mkdir -p "$out"
: >"$log"
n=0
total=14
[ "${SIGNTS_DEMO_SKIP_BUILD:-}" = 1 ] && total=$((total - 3))
command -v ffprobe >/dev/null || total=$((total - 1))
start_all=$(date +%s.%N)

elapsed() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f s", b - a }'; }

failed() {
  local rc=$1 what=$2
  printf 'FAILED (exit %s)\n\n' "$rc"
  echo "--- last lines of $log ---"
  tail -n 25 "$log"
  echo "---"
  echo "demo: '$what' failed; the full log is $log"
  exit 1
}

# step "what" command args...: one line, the command's output into the log.
step() {
  local what=$1
  shift
  n=$((n + 1))
  printf '[%2d/%d] %-58s ' "$n" "$total" "$what"
  printf '\n===== [%d/%d] %s\n$ %s\n' "$n" "$total" "$what" "$*" >>"$log"
  local t0
  t0=$(date +%s.%N)
  "$@" >>"$log" 2>&1 </dev/null
  local rc=$?
  [ $rc -eq 0 ] || failed "$rc" "$what"
  printf '%8s\n' "$(elapsed "$t0")"
}

# note "text": an indented result line under the step before.
note() { printf '        %s\n' "$*"; }

json() { python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"; }

echo "signts demo: the full log goes to $log"
if [ "${SIGNTS_DEMO_SKIP_BUILD:-}" != 1 ]; then
  step "install missing Debian packages (scripts/install-deps.sh)" bash scripts/install-deps.sh
  step "configure ($build, CMake + Ninja)" cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSIGNTS_WERROR="${WERROR:-OFF}" ${CMAKE_ARGS:-}
  step "build (${JOBS:-$(nproc)} jobs)" cmake --build "$build" -j "${JOBS:-$(nproc)}"
fi
[ -x "$signts" ] && note "$("$signts" --version)"

step "import real signing (samples/sgg_essen.pose)" \
  "$signts" import -q --fps 25 samples/sgg_essen.pose -o "$out/essen.baf"
note "$("$signts" info "$out/essen.baf" | head -1 | sed "s|^$out/||")"

for c in v1 v2 v3 v4; do
  step "measure codec $c (eval)" sh -c "\"$signts\" eval -q --codec $c --json \"$out/essen.baf\" > \"$out/eval-$c.json\""
  note "$(json "$out/eval-$c.json" "f\"{j['es_kbps_mean']:.1f} kbit/s, worst bone {j['orient_deg_max']:.2f} deg, fingertips {j['tip_mm_max']:.1f} mm\"")"
done

step "encode v4 (ours) and predict its TS cost" sh -c "\"$signts\" encode --codec v4 \"$out/essen.baf\" -o \"$out/essen.sgn\" &&
  \"$signts\" bitrate --stream \"$out/essen.sgn\" --json > \"$out/predict.json\""
note "$(json "$out/predict.json" "f\"{j['ts_kbps']:.1f} kbit/s on the TS, peak {j['peak_ts_kbps']:.1f} kbit/s\"")"

step "inject into the broadcast TS (samples/broadcast_cbr.ts)" \
  sh -c "\"$signts\" mux samples/broadcast_cbr.ts --motion \"$out/essen.sgn\" -o \"$out/broadcast_signed.ts\" --json > \"$out/mux.json\""
note "$(json "$out/mux.json" "f\"PID 0x{j['pid']:04X} in programme {j['program']}, {j['pes_count']} PES, {j['nulls_replaced']} null packets replaced\"")"
if command -v ffprobe >/dev/null; then
  step "ffprobe reads the signed TS" sh -c "ffprobe -v error -show_entries stream=index,codec_type,codec_name,id \
    -of compact \"$out/broadcast_signed.ts\" | grep '^stream' | sort -u | tee \"$out/ffprobe.txt\""
  note "$(wc -l <"$out/ffprobe.txt") streams: $(grep -o 'codec_type=[a-z]*' "$out/ffprobe.txt" | cut -d= -f2 | sort | uniq -c | awk '{printf "%s%s %s", s, $1, $2; s=", "}')"
fi

step "verify the budget (motion=200k) and chart every PID" sh -c "\"$signts\" bitrate \"$out/broadcast_signed.ts\" \
  --budget motion=200k --plot \"$out/bitrate.png\" --json > \"$out/bitrate.json\""
note "$(json "$out/bitrate.json" "'; '.join(f\"motion 0x{p['pid']:04X}: average {p['kbps_avg']:.1f}, peak {p['kbps_max']:.1f} of {p['budget_kbps']:.0f} kbit/s, \" + ('held' if p['budget_ok'] else 'BROKEN') for p in j['pids'] if p['kind']=='motion')")"

step "extract the signer from the TS and render it (H.264)" "$signts" demux "$out/broadcast_signed.ts" \
  -o "$out/demuxed.baf" --es "$out/demuxed.sgn" --render "$out/signer.mp4"
step "render one frame, and the original beside the decoded one" sh -c "\"$signts\" render \"$out/demuxed.baf\" \
  --frames 40 -o \"$out/signer.png\" && \"$signts\" render \"$out/essen.baf\" --compare \"$out/demuxed.baf\" \
  --frames 40 -o \"$out/compare.png\""

echo
echo "done in $(elapsed "$start_all"). Open:"
describe() { [ -e "$1" ] && printf '  %-28s %s\n' "$1" "$2"; }
describe "$out/signer.mp4" "the signer rendered from the demuxed TS (H.264)"
describe "$out/compare.png" "frame 40: the original pose beside the one decoded from the TS"
describe "$out/signer.png" "frame 40 of the demuxed signer alone"
describe "$out/bitrate.png" "each PID's bitrate over time with its average, peak window and budget"
describe "$out/broadcast_signed.ts" "the broadcast TS with the signing PID (play it: ffplay)"
describe "$out/essen.baf" "the imported motion (signts info, signts view)"
describe "$out/bitrate.json" "the bitrate report; eval-v1/v2/v3/v4.json the codec measurements"
describe "$log" "everything the steps printed"
true
