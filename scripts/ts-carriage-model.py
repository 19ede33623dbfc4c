#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""What the TS carriage of v4 would cost with other framing (docs/format/ts-carriage.md §1.2).

Models the cut rule of split payloads (ts/src/mux/carriage.cpp, pack_units_split:
a PES takes the most whole TS packets the delay allows, or all it allows when that
fills none) over the units of .sgn files, with the unit framing and the PES header
sizes as parameters. With the sizes signts uses (3-byte unit framing, a 14-byte PES
header with PTS, the 2-byte split prefix) it gives `signts bitrate --stream`'s
ts_kbps to the byte on the 32 real clips; other sizes say what a leaner carriage
would save before anyone builds it.

Usage: scripts/ts-carriage-model.py [--json] [--pack-ms MS] [--fps N] CLIP.sgn...
Prints, per clip and as a mean, the TS kbit/s for four variants: as carried, 1-byte
unit framing, a PES header without PTS (9 bytes), and both.
"""
import argparse
import json
import math
import os
import statistics
import sys

TS_PAYLOAD = 184
VARIANTS = [  # name, unit framing bytes, PES header bytes (before the split prefix)
    ("as_carried", 3, 14),
    ("framing_1_byte", 1, 14),
    ("pes_without_pts", 3, 9),
    ("both", 1, 9),
]


def read_units(path):
    """(unit_type, payload_length) of every unit of a .sgn file (type u8, length u16)."""
    data = open(path, "rb").read()
    units, i = [], 0
    while i + 3 <= len(data):
        t, n = data[i], (data[i + 1] << 8) | data[i + 2]
        if t not in (1, 2) or i + 3 + n > len(data):
            raise ValueError(f"{path}: byte {i}: not a unit (type {t}, length {n})")
        units.append((t, n))
        i += 3 + n
    if i != len(data):
        raise ValueError(f"{path}: byte {i}: {len(data) - i} bytes after the last unit")
    return units


def ts_kbps(units, framing, pes_header, pack_ms, fps, split_prefix=2):
    ticks_per_frame = 90000 / fps
    max_ticks = round(pack_ms * 90)
    items, frames = [], 0
    for t, n in units:  # a header (type 1) shares the time of the access unit after it
        items.append([n + framing, round(frames * ticks_per_frame)])
        frames += t == 2
    overhead = pes_header + split_prefix
    window, packets = [], 0

    def cut():
        nonlocal packets
        avail = sum(b for b, _ in window)
        full = (avail + overhead) // TS_PAYLOAD
        take = full * TS_PAYLOAD - overhead if full > 0 else avail
        packets += math.ceil((take + overhead) / TS_PAYLOAD)
        while take > 0 and window:
            if window[0][0] <= take:
                take -= window.pop(0)[0]
            else:
                window[0][0] -= take
                take = 0

    for b, t in items:
        while window and t > window[0][1] + max_ticks:
            cut()
        window.append([b, t])
    while window:
        cut()
    return packets * 188 * 8 / (frames / fps) / 1000 if frames else 0.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("clips", nargs="+", metavar="CLIP.sgn")
    ap.add_argument("--pack-ms", type=float, default=120)
    ap.add_argument("--fps", type=float, default=25)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    rows = {}
    for p in a.clips:
        try:
            units = read_units(p)
        except (OSError, ValueError) as e:
            print(f"ts-carriage-model: {e}", file=sys.stderr)
            return 3
        rows[os.path.basename(p)] = {v: round(ts_kbps(units, f, h, a.pack_ms, a.fps), 3) for v, f, h in VARIANTS}
    mean = {v: round(statistics.mean(r[v] for r in rows.values()), 3) for v, _, _ in VARIANTS}
    at_12 = {v: sum(r[v] <= 12 for r in rows.values()) for v, _, _ in VARIANTS}
    if a.json:
        print(json.dumps({"pack_ms": a.pack_ms, "clips": rows, "mean": mean, "at_or_under_12": at_12}, indent=1))
        return 0
    print("%-44s" % "clip" + "".join("%16s" % v for v, _, _ in VARIANTS))
    for n, r in rows.items():
        print("%-44s" % n[:44] + "".join("%16.3f" % r[v] for v, _, _ in VARIANTS))
    print("%-44s" % "mean" + "".join("%16.3f" % mean[v] for v, _, _ in VARIANTS))
    print("%-44s" % "at or under 12 kbit/s" + "".join("%16d" % at_12[v] for v, _, _ in VARIANTS))
    return 0


if __name__ == "__main__":
    sys.exit(main())
