#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""How much better than v4's predictors any linear predictor could do, in hindsight.

v4 predicts each bone from its last two reconstructions (hold, or constant
velocity, chosen backward-adaptively: docs/format/v4.md §6) and codes what the
prediction misses at the tolerance asked. This script asks how much of that
miss a better predictor could remove. For each group (body, face, left and
right hand) of each clip it takes the points v4's error is measured at: every
bone's joint, its three shell vertices (30 mm along X', Y' and Z', as
`signts eval` places them) and its children's joints, in its parent's frame
(what is left to code once the parent is known; the root's in object space),
on the frames whose group is valid with the four frames before. On those
frames it measures the residual (input minus prediction, RMS over the
group's coordinates, mm) of:

  hold      p[n-1]
  velocity  2 p[n-1] - p[n-2]
  causal    the better of the two over the whole group (v4 chooses per bone
            and per frame, from the past: about as good, or better)
  switch    per point and frame, the better of hold and velocity, chosen
            with hindsight (an oracle: a backward-adaptive choice cannot know)
  lpc       an order-3 linear predictor of the step p[n] - p[n-1] from the
            three steps before, its coefficients fitted by least squares to
            this group of this clip (an oracle: fitted on the frames it
            predicts)
  lpc_pt    the same with coefficients fitted for each point on its own
            (overfits short clips: an optimistic bound)

and the factor F = causal / (the smallest oracle residual); for a clip too
short to fit a predictor (no group valid for 6 predicted frames), F = 1.5,
a little over the largest of the real clips (factor_assumed in the JSON). A predictor whose
residuals are f times smaller leaves what a tolerance f times larger leaves,
where the innovation is large against the tolerance: so `signts eval --codec
v4 --max-error-mm F` estimates (from below: key frames and flags do not
shrink) what v4 would cost at 1 mm with such a predictor. --eval runs it
(with SIGNTS, default build/bin/signts) and prints that rate beside the
clip's rate at 1 mm, with two more: the slack S, the tolerance from 1.00 to
1.50 mm (steps of 0.02) whose stream is the cheapest that still meets every
error target of issue 14 (tips p99 1 mm and max 2 mm, shell p99 1 mm, face
max 1 mm) and its rate, and the rate at S x F mm (both levers at once, the
errors then not checked); then the rate with one key frame (--key-interval
255: random access for free, with no context reset, which no joinable
stream has) and the bound: one key frame at S x F x 2^0.3 mm, where 2^0.3
is the most a better quantiser cell could win (the best 3-D lattice for a
largest error, body-centred cubic, needs 1.86 times fewer cells than a
cubic grid: 0.30 bit a coded component). A clip whose bound is over a rate
cannot reach it by a better linear predictor, the targets' slack, cheaper
random access and a better quantiser together. docs/codecs.md ("What a better codec could still win")
holds the figures.

Usage: PYTHONPATH=build/python scripts/motion-predictability.py [--json] [--eval] CLIP.baf...
Needs the signts Python module (make builds it into build/python).
"""
import argparse
import json
import math
import os
import subprocess
import sys

try:
    import numpy as np
    import signts
except ImportError as e:  # the module is built by `make`
    sys.exit(f"motion-predictability.py: {e} (set PYTHONPATH=build/python after make)")

GROUP_BONES = {"body": (0, 16), "face": (16, 36), "left_hand": (36, 57), "right_hand": (57, 78)}
SHELL_MM = 30.0
ORDER = 3  # steps the oracle predictor looks back at
# What the best 3-D lattice could win over v4's cubic steps, as a tolerance factor: for the
# same largest error, the body-centred cubic lattice needs 1.86 times fewer cells than the
# cubic (covering thickness 1.4635 against 2.7207), 0.30 bit a coded component.
LATTICE = 2**0.30
# F for a clip with no group valid for 2 x ORDER predicted frames: the largest factor the 32
# real clips give (1.43-1.49 as they import now and before session 22), rounded up.
ASSUMED_FACTOR = 1.5


def rotate(q, v):
    """Rotates v (3,) by the quaternions q (..., 4: x, y, z, w)."""
    u, w = q[..., :3], q[..., 3:4]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def measured_points(clip):
    """frames x points x 3: for each bone, its joint, its three shell vertices and its
    children's joints, in its parent's frame (object space for the root)."""
    pos = clip.positions("local").astype(np.float64)
    quat = clip.quaternions("local").astype(np.float64)
    parents = clip.hierarchy
    pts = []
    for b in range(pos.shape[1]):
        own = [pos[:, b]] + [pos[:, b] + rotate(quat[:, b], axis) for axis in np.eye(3) * SHELL_MM]
        own += [pos[:, b] + rotate(quat[:, b], pos[:, c]) for c in range(len(parents)) if parents[c] == b]
        pts.append((b, np.stack(own, axis=1)))
    return pts


def rms(r):
    return float(np.sqrt((r**2).mean())) if r.size else float("nan")


def lpc_residual(steps, per_point):
    """steps: k x points x 3, the last axis-0 entries the step to predict and ORDER before it.

    Returns the residual of the least-squares order-ORDER predictor of the step."""
    # steps[:, 0] is the step at n, steps[:, j] the step at n - j.
    y = steps[:, 0]
    x = steps[:, 1:]
    if per_point:
        out = np.empty_like(y)
        for p in range(y.shape[1]):
            a = x[:, :, p, :].transpose(0, 2, 1).reshape(-1, ORDER)
            b = y[:, p, :].reshape(-1)
            coef, *_ = np.linalg.lstsq(a, b, rcond=None)
            out[:, p, :] = y[:, p, :] - (x[:, :, p, :] * coef[None, :, None]).sum(axis=1)
        return out
    a = x.transpose(0, 2, 3, 1).reshape(-1, ORDER)
    b = y.reshape(-1)
    coef, *_ = np.linalg.lstsq(a, b, rcond=None)
    return y - (x * coef[None, :, None, None]).sum(axis=1)


def group_figures(points, valid):
    out = {}
    for gi, name in enumerate(signts.GROUPS):
        lo, hi = GROUP_BONES[name]
        ok = valid[:, gi]
        run = np.ones(len(ok) - ORDER - 1, dtype=bool) if len(ok) > ORDER + 1 else np.zeros(0, dtype=bool)
        for j in range(ORDER + 2):
            run &= ok[j : len(ok) - ORDER - 1 + j]
        frames = np.nonzero(run)[0] + ORDER + 1  # n, with n-1 .. n-ORDER-1 valid too
        if len(frames) < 2 * ORDER:
            out[name] = None
            continue
        p = np.concatenate([q for b, q in points if lo <= b < hi], axis=1)
        cur = p[frames]
        hold = cur - p[frames - 1]
        vel = cur - (2 * p[frames - 1] - p[frames - 2])
        causal = hold if rms(hold) <= rms(vel) else vel
        switch = np.where(
            (np.linalg.norm(hold, axis=-1) <= np.linalg.norm(vel, axis=-1))[..., None], hold, vel
        )
        steps = np.stack([p[frames - j] - p[frames - j - 1] for j in range(ORDER + 1)], axis=1)
        lpc = lpc_residual(steps, per_point=False)
        lpc_pt = lpc_residual(steps, per_point=True)
        r = {k: round(rms(v), 3) for k, v in
             (("hold", hold), ("velocity", vel), ("causal", causal), ("switch", switch), ("lpc", lpc), ("lpc_pt", lpc_pt))}
        r["frames"] = int(len(frames))
        best = min(r["switch"], r["lpc"], r["lpc_pt"])
        r["factor"] = round(r["causal"] / best, 3) if best > 0 else None
        out[name] = r
    return out


def clip_factor(groups):
    """The factor over the groups, weighted by their points' causal residual energy."""
    num = den = 0.0
    for g in groups.values():
        if g and g["factor"]:
            w = g["causal"] ** 2 * g["frames"]
            num += w * math.log2(g["factor"])
            den += w
    return round(2 ** (num / den), 3) if den else None


def v4_eval(signts_bin, path, tolerance, key_interval=None):
    cmd = [signts_bin, "eval", "-q", "--codec", "v4", "--max-error-mm", f"{tolerance:.3f}", "--json", path]
    if key_interval:
        cmd[-2:-2] = ["--key-interval", str(key_interval)]
    try:
        r = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as e:
        sys.exit(f"motion-predictability.py: {signts_bin}: {e.strerror} (set SIGNTS to the signts binary)")
    if r.returncode != 0:
        last = (r.stderr.strip().splitlines() or [f"exit {r.returncode}"])[-1]
        sys.exit(f"motion-predictability.py: {' '.join(cmd)}: {last}")
    return json.loads(r.stdout)


def meets_targets(e):
    """Issue 14's error targets: tips p99 / max 1 / 2 mm, shell p99 1 mm, face max 1 mm."""
    return e["tip_mm_p99"] <= 1.0 and e["tip_mm_max"] <= 2.0 and e["shell_mm_p99"] <= 1.0 and e["face_mm_max"] <= 1.0


def slack(signts_bin, path):
    """The cheapest v4 stream over tolerances 1.00-1.50 mm that still meets every error target."""
    best = None
    for i in range(26):
        t = 1.0 + 0.02 * i
        e = v4_eval(signts_bin, path, t)
        if meets_targets(e) and (best is None or e["es_kbps_total_mean"] < best[1]):
            best = (t, e["es_kbps_total_mean"])
    return best


def main(argv):
    ap = argparse.ArgumentParser(prog="motion-predictability.py", description=__doc__.strip().splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print a JSON report")
    ap.add_argument("--eval", action="store_true", help="also run signts eval at 1 mm and at F mm")
    ap.add_argument("--fps", type=float, default=25.0, help="import rate of non-BAF files (default 25)")
    ap.add_argument("clips", nargs="+", metavar="CLIP")
    a = ap.parse_args(argv)
    signts_bin = os.environ.get("SIGNTS", "build/bin/signts")
    report = []
    for i, path in enumerate(a.clips):
        if sys.stderr.isatty():
            print(f"\r{i + 1}/{len(a.clips)} {os.path.basename(path)[:50]:50s}", end="", file=sys.stderr)
        try:
            with open(path, "rb") as f:
                is_baf = f.read(4) == b"BAF "
            clip = signts.read_baf(path) if is_baf else signts.import_motion(path, fps=a.fps)
        except (signts.Error, OSError) as e:
            sys.exit(f"motion-predictability.py: {path}: {e}" if isinstance(e, OSError) else f"motion-predictability.py: {e}")
        groups = group_figures(measured_points(clip), clip.valid())
        entry = {"clip": path, "frames": clip.frame_count, "groups": groups, "factor": clip_factor(groups)}
        if not entry["factor"]:
            # too short to fit a predictor: assume the largest factor of the real clips
            entry["factor"], entry["factor_assumed"] = ASSUMED_FACTOR, True
        if a.eval:
            entry["v4_kbps_1mm"] = round(v4_eval(signts_bin, path, 1.0)["es_kbps_total_mean"], 3)
            entry["v4_kbps_at_factor"] = round(v4_eval(signts_bin, path, entry["factor"])["es_kbps_total_mean"], 3)
            t, kbps = slack(signts_bin, path) or (1.0, entry["v4_kbps_1mm"])
            entry["slack_mm"] = round(t, 2)
            entry["v4_kbps_slack"] = round(kbps, 3)
            entry["v4_kbps_both"] = round(
                v4_eval(signts_bin, path, t * entry["factor"])["es_kbps_total_mean"], 3)
            entry["v4_kbps_one_key"] = round(v4_eval(signts_bin, path, 1.0, 255)["es_kbps_total_mean"], 3)
            entry["v4_kbps_bound"] = round(
                v4_eval(signts_bin, path, t * entry["factor"] * LATTICE, 255)["es_kbps_total_mean"], 3)
        report.append(entry)
    if sys.stderr.isatty():
        print("\r" + " " * 60 + "\r", end="", file=sys.stderr)
    if a.json:
        print(json.dumps({"schema_version": 1, "command": "motion-predictability", "order": ORDER,
                          "clips": report}, indent=2))
        return
    head = f"{'clip':32s} {'F':>6s}"
    if a.eval:
        head += f" {'1 mm':>7s} {'F mm':>7s} {'S':>5s} {'S mm':>7s} {'SF mm':>7s} {'1 key':>7s} {'bound':>7s}"
    print(head + "  " + "  ".join(f"{g:>30s}" for g in signts.GROUPS))
    for r in report:
        line = f"{os.path.basename(r['clip'])[-32:]:32s} {r['factor']:5.2f}{'*' if r.get('factor_assumed') else ' '}"
        if a.eval and "v4_kbps_1mm" in r:
            line += (f" {r['v4_kbps_1mm']:7.2f} {r['v4_kbps_at_factor']:7.2f} {r['slack_mm']:5.2f}"
                     f" {r['v4_kbps_slack']:7.2f} {r['v4_kbps_both']:7.2f} {r['v4_kbps_one_key']:7.2f}"
                     f" {r['v4_kbps_bound']:7.2f}")
        elif a.eval:
            line += " " * 54
        cells = []
        for g in signts.GROUPS:
            f = r["groups"][g]
            cells.append(f"{'-':>30s}" if f is None else
                         f"{f['causal']:6.2f} {f['switch']:6.2f} {f['lpc']:6.2f} {f['lpc_pt']:6.2f} {f['factor']:5.2f}")
        print(line + "  " + "  ".join(cells))
    print("(per group: causal / switch / lpc / lpc_pt residual RMS, mm, and their factor; "
          "F: the clip's factor (*: assumed, too short); v4 kbit/s with headers at 1 mm, at F mm, at the slack S (the cheapest "
          "tolerance from 1 to 1.5 mm that meets every error target), at S x F mm, with one key "
          "frame at 1 mm, and the bound: one key frame at S x F x 2^0.3 mm)")


if __name__ == "__main__":
    main(sys.argv[1:])
