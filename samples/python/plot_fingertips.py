#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""A recorded TS -> numpy -> a plot of the fingertip paths.

    PYTHONPATH=build/python /usr/bin/python3 samples/python/plot_fingertips.py signed.ts fingertips.png

Demuxes and decodes the motion, takes the object-space positions of the ten
fingertips (frames x 10 x 3), and plots each one's path seen from the front
(x right, y up), frames where its hand was not captured left out.
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import signts  # noqa: E402

FINGERS = ["thumb", "index", "middle", "ring", "little"]


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        clip = signts.demux(argv[1])
    except signts.Error as e:
        print(f"plot_fingertips: {e}", file=sys.stderr)
        return 1
    tips = signts.fingertips()
    pos = clip.positions()[:, tips, :]  # frames x 10 x 3
    valid = clip.valid()
    hand_valid = {"left": valid[:, signts.GROUPS.index("left_hand")],
                  "right": valid[:, signts.GROUPS.index("right_hand")]}
    fig, ax = plt.subplots(figsize=(7, 7))
    for i, tip in enumerate(tips):
        hand = "left" if i < 5 else "right"
        path = np.where(hand_valid[hand][:, None], pos[:, i, :2], np.nan)
        ax.plot(path[:, 0], path[:, 1], lw=1, label=f"{hand} {FINGERS[i % 5]}",
                ls="-" if hand == "right" else "--")
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"fingertip paths, {len(clip)} frames at {clip.fps:g} fps")
    ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=100)
    print(f"{argv[2]}: {len(clip)} frames, {len(tips)} fingertips")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
