#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Rate-distortion curve of codec v4 over --max-error-mm 0.25..4 on three
# representative clips (docs/codecs.md): a keypoint signer (sgg_essen), a long
# MediaPipe clip (mediapipe_long) and optical hand mocap (cup1_leftHand).
# Writes docs/v4-rd.dat and docs/v4-rd.png (gnuplot, else matplotlib).
# Usage: scripts/v4-rd-curve.sh [BUILD_DIR]
set -euo pipefail
build=${1:-build}
signts="$build/bin/signts"
root="$(cd "$(dirname "$0")/.." && pwd)"
shared="$root/../shared/data/motion"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
dat="$root/docs/v4-rd.dat"
clips=("slp-s2s/sgg_essen.pose" "slp-pose/mediapipe_long.pose" "manipnet/cup1_leftHand.bvh")
{
  echo "# signts eval --codec v4 --max-error-mm T (imported at 25 fps); scripts/v4-rd-curve.sh"
  echo "# clip T_mm es_kbps_total tip_p99_mm tip_max_mm shell_p99_mm shell_max_mm face_max_mm"
  for rel in "${clips[@]}"; do
    name=$(basename "$rel"); name=${name%.*}
    "$signts" import -q --fps 25 "$shared/$rel" -o "$work/$name.baf"
    for t in 0.25 0.35 0.5 0.7 1 1.4 2 2.8 4; do
      "$signts" eval -q --codec v4 --max-error-mm "$t" --json "$work/$name.baf" |
        python3 -c "import json,sys; j=json.load(sys.stdin); print('$name', $t, j['es_kbps_total_mean'], j['tip_mm_p99'], j['tip_mm_max'], j['shell_mm_p99'], j['shell_mm_max'], j['face_mm_max'])"
    done
    echo; echo
  done
} > "$dat"
if command -v gnuplot >/dev/null; then
  gnuplot <<GP
set terminal pngcairo size 900,560 noenhanced
set output "$root/docs/v4-rd.png"
set title "signts v4: rate against the object-space tolerance (--max-error-mm)"
set xlabel "tolerance T (mm, log scale)"
set ylabel "elementary stream incl. headers (kbit/s)"
set logscale x 2
set grid
set key top right
names = "sgg_essen mediapipe_long cup1_leftHand"
plot for [i=0:2] "$dat" index i using 2:3 with linespoints lw 2 title word(names, i + 1)
GP
elif /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  # No gnuplot: the same plot with Debian's matplotlib (python3-matplotlib).
  MPLBACKEND=Agg /usr/bin/python3 - "$dat" "$root/docs/v4-rd.png" <<'PY'
import sys
import matplotlib.pyplot as plt
curves = {}
for line in open(sys.argv[1]):
    f = line.split()
    if len(f) >= 3 and not line.startswith("#"):
        curves.setdefault(f[0], []).append((float(f[1]), float(f[2])))
fig, ax = plt.subplots(figsize=(9, 5.6), dpi=100)
for name, pts in curves.items():
    ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", linewidth=2, label=name)
ax.set_xscale("log", base=2)
ax.set_title("signts v4: rate against the object-space tolerance (--max-error-mm)")
ax.set_xlabel("tolerance T (mm, log scale)")
ax.set_ylabel("elementary stream incl. headers (kbit/s)")
ax.grid(True)
ax.legend(loc="upper right")
fig.savefig(sys.argv[2], metadata={"Software": None})
PY
else
  echo "v4-rd-curve.sh: neither gnuplot nor matplotlib: docs/v4-rd.png not redrawn" >&2
fi
echo "wrote $dat"
