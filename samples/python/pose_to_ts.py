#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""MediaPipe .pose -> a signed transport stream.

    PYTHONPATH=build/python /usr/bin/python3 samples/python/pose_to_ts.py \
        samples/sgg_essen.pose samples/broadcast_cbr.ts signed.ts [codec]

Imports the pose file onto the 78-bone avatar, encodes it, and injects it into
the broadcast TS in place of null packets.
"""
import sys

import signts


def main(argv):
    if len(argv) not in (4, 5):
        print(__doc__, file=sys.stderr)
        return 2
    pose, ts_in, ts_out = argv[1:4]
    codec = argv[4] if len(argv) == 5 else "v1"
    try:
        clip = signts.import_motion(pose)
        stats = signts.mux(ts_in, clip, ts_out, codec=codec)
    except signts.Error as e:
        print(f"pose_to_ts: {e}", file=sys.stderr)
        return 1
    print(f"{clip!r} -> {ts_out}: PID 0x{stats['pid']:04X} in programme {stats['program']}, "
          f"{stats['pes_count']} PES, {stats['nulls_replaced']} null packets replaced")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
