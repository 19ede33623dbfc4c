#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""How much of a clip's motion a constant-velocity predictor cannot follow.

For each group (body, face, left and right hand) of each clip (BAF, or any
motion file `signts import` reads, imported with --fps, default 25): the
object-space joint positions of its bones, frame to frame, on the frames
where the group is valid three frames in a row. Prints per group:

  jitter  the median over frames of rms(d2) / sqrt(6), mm, with
          d2 = p[n+1] - 2 p[n] + p[n-1] and the rms over the group's
          coordinates: the standard deviation of white noise that would leave
          the same second differences (for white noise of s mm, d2 has
          variance 6 s^2). The median over frames: a tracker's rare jumps do
          not count, a frame's still points do (they lower its rms).
  speed   the median over frames of rms(p[n+1] - p[n]), mm a frame

Motion that a predictor follows has a small second difference whatever its
speed; tracker noise and sudden moves have a large one. docs/codecs.md sets
these figures beside v4's rate ("Why the keypoint clips stay above 8 kbit/s").

Usage: PYTHONPATH=build/python scripts/motion-jitter.py [--json] [--fps N] CLIP...
Needs the signts Python module (make builds it into build/python).
"""
import argparse
import json
import math
import sys

try:
    import numpy as np
    import signts
except ImportError as e:  # the module is built by `make`
    sys.exit(f"motion-jitter.py: {e} (set PYTHONPATH=build/python after make)")

GROUP_BONES = {"body": (0, 16), "face": (16, 36), "left_hand": (36, 57), "right_hand": (57, 78)}


def group_figures(positions, valid):
    out = {}
    for gi, name in enumerate(signts.GROUPS):
        lo, hi = GROUP_BONES[name]
        ok = valid[:, gi]
        three = ok[2:] & ok[1:-1] & ok[:-2]
        two = ok[1:] & ok[:-1]
        if three.sum() < 1:
            out[name] = None
            continue
        p = positions[:, lo:hi]
        d2 = (p[2:] - 2 * p[1:-1] + p[:-2])[three]
        d1 = (p[1:] - p[:-1])[two]
        out[name] = {
            "jitter_mm": round(float(np.median(np.sqrt((d2**2).mean(axis=(1, 2))))) / math.sqrt(6), 3),
            "speed_mm_per_frame": round(float(np.median(np.sqrt((d1**2).mean(axis=(1, 2))))), 3),
            "frames": int(three.sum()),
        }
    return out


def main(argv):
    ap = argparse.ArgumentParser(prog="motion-jitter.py", description=__doc__.strip().splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print a JSON report")
    ap.add_argument("--fps", type=float, default=25.0, help="import rate of non-BAF files (default 25)")
    ap.add_argument("clips", nargs="+", metavar="CLIP")
    a = ap.parse_args(argv)
    as_json = a.json
    report = []
    for path in a.clips:
        try:
            with open(path, "rb") as f:
                is_baf = f.read(4) == b"BAF "
            clip = signts.read_baf(path) if is_baf else signts.import_motion(path, fps=a.fps)
        except (signts.Error, OSError, ValueError) as e:
            sys.exit(f"motion-jitter.py: {path}: {e}" if isinstance(e, OSError) else f"motion-jitter.py: {e}")
        pos = clip.positions("global").astype(np.float64)
        report.append({"clip": path, "frames": clip.frame_count, "groups": group_figures(pos, clip.valid())})
    if as_json:
        print(json.dumps({"schema_version": 1, "command": "motion-jitter", "clips": report}, indent=2))
        return
    print(f"{'clip':40s} " + " ".join(f"{g:>18s}" for g in signts.GROUPS))
    for r in report:
        cells = []
        for g in signts.GROUPS:
            f = r["groups"][g]
            cells.append(f"{'-':>18s}" if f is None else f"{f['jitter_mm']:7.2f} / {f['speed_mm_per_frame']:6.2f}  ")
        print(f"{r['clip'][-40:]:40s} " + " ".join(cells))
    print("(jitter / speed, mm; '-': the group is not captured)")


if __name__ == "__main__":
    main(sys.argv[1:])
