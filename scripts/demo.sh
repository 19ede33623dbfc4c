#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The main job on the bundled samples (make demo): real signing keypoints onto the
# avatar, the three codecs measured, the motion injected into a broadcast TS, the
# budget verified, and the signer extracted and rendered from the TS again.
set -euo pipefail
build=${1:-build}
signts="$build/bin/signts"
out=out/demo
mkdir -p "$out"
step() { printf '\n== %s\n' "$*"; }

step "import real signing (samples/sgg_essen.pose, MediaPipe Holistic, MIT) onto the 78-bone avatar"
"$signts" import -q --fps 25 samples/sgg_essen.pose -o "$out/essen.baf"
"$signts" info "$out/essen.baf"

step "the seed document's codecs on it"
for c in v1 v2 v3; do
  "$signts" eval -q --codec "$c" --json "$out/essen.baf" > "$out/eval-$c.json"
  python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(f\"{j['codec']}: {j['es_kbps_mean']:6.1f} kbit/s, worst bone {j['orient_deg_max']:6.2f} deg, fingertips {j['tip_mm_max']:6.1f} mm\")" "$out/eval-$c.json"
done

step "encode v1 and predict its cost in a transport stream"
"$signts" encode --codec v1 "$out/essen.baf" -o "$out/essen.sgn"
"$signts" bitrate --stream "$out/essen.sgn"

step "inject into a constant-rate broadcast TS (samples/broadcast_cbr.ts), replacing null packets"
"$signts" mux samples/broadcast_cbr.ts --motion "$out/essen.sgn" -o "$out/broadcast_signed.ts" --json > "$out/mux.json"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print({k: j[k] for k in j if k in ('pid','program','pes_count','nulls_replaced','packets_written')})" "$out/mux.json"
if command -v ffprobe >/dev/null; then
  ffprobe -v error -show_entries stream=index,codec_type,codec_name,id -of compact "$out/broadcast_signed.ts" | grep "^stream" | sort -u
fi

step "verify every PID's budget (signing: 200 kbit/s)"
"$signts" bitrate "$out/broadcast_signed.ts" --budget motion=200k --plot "$out/bitrate.png"

step "extract the signer from the TS and render it"
"$signts" demux "$out/broadcast_signed.ts" -o "$out/demuxed.baf" --es "$out/demuxed.sgn" --render "$out/signer.mp4"
"$signts" render "$out/demuxed.baf" --frames 40 -o "$out/signer.png"
"$signts" render "$out/essen.baf" --compare "$out/demuxed.baf" --frames 40 -o "$out/compare.png"

step "results in $out/"
ls -l "$out"
echo
echo "Watch $out/signer.mp4 (the signer rendered from the demuxed TS); $out/signer.png is one frame,"
echo "$out/compare.png the original beside the decoded pose, $out/bitrate.png the per-PID bitrate."
