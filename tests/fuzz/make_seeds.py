#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Writes the raw seed corpora for the fuzz targets (docs/design/fuzzing.md).

  make_seeds.py SIGNTS_BIN OUT_DIR

OUT_DIR/<target>/ gets: cuts of the bundled samples, small clips made with
`signts generate --seconds 1` and encoded with each codec, and the cases of
the malformed-input tables in tests/ (truncations, bad counts, bad lengths)
as files. Hostile inputs for the bounded-resources tests (huge counts and
lengths) are named hostile-*. The committed corpus is this output minimized
with libFuzzer -merge=1 (make fuzz-merge), plus every crash regression.
"""
import os
import struct
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SIGNTS, OUT = sys.argv[1], sys.argv[2]
TMP = tempfile.mkdtemp(prefix="signts-seeds-")


def put(target, name, data):
    d = os.path.join(OUT, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def run(*args):
    subprocess.run([SIGNTS, *args], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def crc32_mpeg2(data):
    crc = 0xFFFFFFFF
    for b in data:
        crc ^= b << 24
        for _ in range(8):
            crc = ((crc << 1) ^ 0x04C11DB7) & 0xFFFFFFFF if crc & 0x80000000 else (crc << 1) & 0xFFFFFFFF
    return crc


def packets(ts):
    return [ts[i:i + 188] for i in range(0, len(ts) - 187, 188)]


# ---- transport streams ------------------------------------------------------
ts = open(os.path.join(ROOT, "samples", "broadcast_cbr.ts"), "rb").read()
pk = packets(ts)
window = b"".join(pk[320:360])  # PAT, PMT, 3 PCRs, video PES starts, nulls
clip = os.path.join(TMP, "clip.baf")
run("generate", "--seconds", "1", "-o", clip)
muxed = os.path.join(TMP, "muxed.ts")
run("mux", os.path.join(ROOT, "samples", "broadcast_cbr.ts"), "--motion", clip, "-o", muxed)
mpk = packets(open(muxed, "rb").read())
pids = [((p[1] & 0x1F) << 8) | p[2] for p in mpk]
motion = [i for i, p in enumerate(mpk) if pids[i] not in (0, 0x11, 0x100, 0x101, 0x1000, 0x1FFF)]
first = motion[0] if motion else 0
# the motion PES need the PAT and PMT before them
mwindow = b"".join([mpk[i] for i in range(len(mpk)) if pids[i] in (0, 0x1000)][:2] + mpk[first:first + 30])


def ts_variants(base, all_variants):
    p = packets(base)
    out = {"cut": base}
    if not all_variants:
        cc = bytearray(base)
        for i in range(0, len(cc), 188 * 4):
            cc[i + 3] ^= 0x05  # continuity errors
        out["cc-errors"] = bytes(cc)
        out["truncated"] = base[:188 * 7 + 100]
        return out
    af = bytearray(base)
    af[188 * 3 + 3] |= 0x30
    af[188 * 3 + 4] = 184  # adaptation_field_length past the packet
    out["af-length-184"] = bytes(af)
    sl = bytearray(base)
    sl[5 + 1] = 0xBF  # PAT section_length 0xFFF: past the packet and the 1021 limit
    sl[5 + 2] = 0xFF
    out["section-length-4095"] = bytes(sl)
    out["lost-sync"] = base[:188 * 5] + b"\x00" * 77 + base[188 * 5:]
    out["truncated"] = base[:188 * 7 + 100]
    out["m2ts-192"] = b"".join(b"\x00\x00\x00\x00" + x for x in p)
    cc = bytearray(base)
    for i in range(0, len(cc), 188 * 4):
        cc[i + 3] ^= 0x05  # continuity errors
    out["cc-errors"] = bytes(cc)
    return out


for target in ("ts_psi", "pes_assembler", "bitrate", "mux", "motion_demux"):
    for name, data in ts_variants(window, True).items():
        put(target, "broadcast-" + name, data if target != "pes_assembler" else b"\x00" + data)
    for name, data in ts_variants(mwindow, False).items():
        put(target, "muxed-" + name, data if target != "pes_assembler" else b"\x01" + data)
# v4 packed into split payloads (ts-carriage.md §1.2): units that flow across PES
v4sgn = os.path.join(TMP, "clip-v4.sgn")
run("encode", clip, "--codec", "v4", "-o", v4sgn)
split_ts = os.path.join(TMP, "split.ts")
run("mux", os.path.join(ROOT, "samples", "broadcast_cbr.ts"), "--motion", v4sgn, "-o", split_ts)
spk = packets(open(split_ts, "rb").read())
spids = [((p[1] & 0x1F) << 8) | p[2] for p in spk]
smotion = [i for i, p in enumerate(spk) if spids[i] not in (0, 0x11, 0x100, 0x101, 0x1000, 0x1FFF)]
if smotion:
    psi = [spk[i] for i in range(len(spk)) if spids[i] in (0, 0x1000)][:2]
    motion_only = psi + [spk[i] for i in smotion[:24]]  # the motion PID's packets back to back
    for name, data in ts_variants(b"".join(motion_only), False).items():
        put("motion_demux", "split-v4-" + name, data)
        put("pes_assembler", "split-v4-" + name, b"\x01" + data)
# issue 11: PAT, PMT, two equal PCRs, nulls (54 packets): an empty optional in the mux
pcr2 = bytearray(pk[336])
pcr2[6:12] = pk[322][6:12]
put("mux", "regress-mux-equal-pcrs", pk[320] + pk[321] + pk[322] + bytes(pcr2) + pk[330] * 50)
# PES header with PES_header_data_length past the packet
bad_pes = bytearray(188)
bad_pes[0:4] = b"\x47\x41\x02\x10"
bad_pes[4:13] = b"\x00\x00\x01\xBD\x00\x20\x80\x80\xF0"
put("pes_assembler", "pes-header-length", b"\x00" + bytes(bad_pes))
# PES_packet_length 65535 on a tiny stream (the assembler must not wait for or allocate it)
huge = bytearray(bad_pes)
huge[8:13] = b"\xFF\xFF\x80\x80\x05"
put("pes_assembler", "hostile-pes-length-65535", b"\x01" + bytes(huge) * 3)

# ---- motion streams (.sgn) -----------------------------------------------------
baf_text = open(clip, encoding="utf-8").read()


def units(data):
    out, off = [], 0
    while off + 3 <= len(data):
        n = (data[off + 1] << 8) | data[off + 2]
        out.append((data[off], data[off + 3:off + 3 + n]))
        off += 3 + n
    return out


def unit(t, payload):
    return bytes([t]) + struct.pack(">H", len(payload)) + payload


def with_crc(h):
    return h[:-4] + struct.pack(">I", crc32_mpeg2(h[:-4]))


for codec in ("v1", "v2", "v3", "v4"):
    sgn_path = os.path.join(TMP, codec + ".sgn")
    run("encode", "--codec", codec, clip, "-o", sgn_path)
    us = units(open(sgn_path, "rb").read())
    header = us[0][1]
    aus = [p for t, p in us if t == 2]
    target = "sgn_" + codec
    short = unit(1, header) + b"".join(unit(2, a) for a in aus[:3])
    put(target, "clip-3-units", short)
    put(target, "repeated-header", unit(1, header) + unit(2, aus[0]) + unit(1, header) + unit(2, aus[1]))
    put(target, "au-before-header", unit(2, aus[0]) + unit(1, header) + unit(2, aus[1]))
    put(target, "au-truncated", unit(1, header) + unit(2, aus[0][: len(aus[0]) // 2]))
    put(target, "au-trailing-bytes", unit(1, header) + unit(2, aus[0] + b"\x00\x00"))
    put(target, "unit-cut-short", short[:-7])
    h = bytearray(header)
    h[12] = 79  # bone_count
    put(target, "bone-count-79", unit(1, with_crc(bytes(h))) + unit(2, aus[0]))
    h = bytearray(header)
    h[10] = 8  # frames_per_au
    put(target, "frames-per-au-8", unit(1, with_crc(bytes(h))) + unit(2, aus[0]))
    tables_at = 13 + 78 * 16
    if len(header) > tables_at + 4:
        h = bytearray(header)
        h[tables_at + 1 + 3] = 7  # first table's version
        put(target, "table-version-7", unit(1, with_crc(bytes(h))) + unit(2, aus[0]))
        h = bytearray(header[: tables_at + 1 + 3 + 40]) + b"\x00\x00\x00\x00"
        h[tables_at] = 1
        h[tables_at + 2:tables_at + 4] = struct.pack(">H", 40)
        put(target, "tables-truncated", unit(1, with_crc(bytes(h))) + unit(2, aus[0]))
        h = bytearray(header)
        h[tables_at + 2:tables_at + 4] = b"\xFF\xFF"  # a table length past the header
        put(target, "hostile-table-length", unit(1, with_crc(bytes(h))) + unit(2, aus[0]))
    if codec == "v3":
        au = bytearray(aus[0])
        au[0] = 200  # frame_count
        put(target, "hostile-frame-count", unit(1, header) + unit(2, bytes(au)))
        au = bytearray(aus[0])
        au[1:3] = b"\xFF\xFF"  # group_bytes
        put(target, "hostile-group-bytes", unit(1, header) + unit(2, bytes(au)))

# ---- tables files ---------------------------------------------------------------
tables = os.path.join(TMP, "t.tables")
run("train", clip, "-o", tables)
tb = open(tables, "rb").read()
put("tables_file", "trained", tb)
put("tables_file", "truncated", tb[:100])
put("tables_file", "hostile-count-255", tb[:5] + b"\xFF" + tb[6:])
put("tables_file", "hostile-table-length", tb[:7] + b"\xFF\xFF" + tb[9:])
put("tables_file", "empty-list", b"SGTB\x01\x00" + struct.pack(">I", crc32_mpeg2(b"SGTB\x01\x00")))

# ---- BAF --------------------------------------------------------------------------
lines = baf_text.splitlines(keepends=True)
frame_lines = [i for i, l in enumerate(lines) if l.startswith("frame")]
two = "".join(lines[: frame_lines[2]]) if len(frame_lines) > 2 else baf_text
put("baf", "clip-2-frames", two)
head = "".join(lines[: frame_lines[0]])
put("baf", "header-only", head)
put("baf", "skeleton-79", two.replace(" 78\n", " 79\n", 1))
put("baf", "twelve-numbers", two.rsplit(" ", 1)[0] + "\n")
put("baf", "hostile-frames", head.replace("frames 25", "frames 4000000000") + "".join(lines[frame_lines[0]:frame_lines[1]]))
put("baf", "truncated", two[: len(two) // 2])

# ---- BVH ------------------------------------------------------------------------
small_bvh = ("HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 100 0\n"
             "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
             "\tJOINT Arm\n\t{\n\t\tOFFSET 10 0 0\n\t\tCHANNELS 3 Yrotation Xrotation Zrotation\n"
             "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 20 0 0\n\t\t}\n\t}\n}\n"
             "MOTION\nFrames:\t2\nFrame Time: 0.04\n1 2 3 0 0 0 0 0 90\n4 5 6 0 0 0 10 20 30   \n")
put("bvh", "small", small_bvh)
put("bvh", "hostile-frames", small_bvh.replace("Frames:\t2", "Frames: 4000000000"))
put("bvh", "hostile-channels", small_bvh.replace("CHANNELS 3", "CHANNELS 4000000000"))
no_ch = (small_bvh.replace("CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation", "CHANNELS 0")
         .replace("CHANNELS 3 Yrotation Xrotation Zrotation", "CHANNELS 0")
         .replace("1 2 3 0 0 0 0 0 90\n4 5 6 0 0 0 10 20 30   \n", "\n\n"))
put("bvh", "no-channels", no_ch)
put("bvh", "hostile-no-channels-frames", no_ch.replace("Frames:\t2", "Frames: 100000000"))
put("bvh", "deep-nesting", "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n" + "JOINT j\n{\nOFFSET 0 0 0\nCHANNELS 0\n" * 300)
put("bvh", "truncated", small_bvh[:150])
bvh_path = os.path.join(TMP, "clip.bvh")
run("export", clip, "-o", bvh_path)
bl = open(bvh_path, encoding="utf-8").read().splitlines(keepends=True)
m = next(i for i, l in enumerate(bl) if l.startswith("MOTION"))
put("bvh", "signts-78-2-frames", "".join(bl[:m]) + "MOTION\nFrames: 2\nFrame Time: 0.04\n" + "".join(bl[m + 3:m + 5]))

# ---- sgn_v4 with a walking root (revision 3 on codes the root's position) ---------
# The exported clip with its root moved 1 m forward over the frames, imported back
# and encoded in v4 with a key frame every 10 frames.
walk = []
for i, l in enumerate(bl[m + 3:]):
    v = l.split()
    if len(v) < 3:
        continue
    v[0] = "%.3f" % (20.0 * i)
    v[1] = "%.3f" % (float(v[1]) + 5.0 * (i % 7))
    walk.append(" ".join(v) + "\n")
walk_bvh = os.path.join(TMP, "walk.bvh")
with open(walk_bvh, "w", encoding="utf-8") as f:
    f.write("".join(bl[:m]) + "MOTION\nFrames: %d\nFrame Time: 0.04\n" % len(walk) + "".join(walk))
walk_baf = os.path.join(TMP, "walk.baf")
run("import", "--fps", "25", walk_bvh, "-o", walk_baf)
walk_sgn = os.path.join(TMP, "walk.sgn")
run("encode", "--codec", "v4", "--key-interval", "10", walk_baf, "-o", walk_sgn)
put("sgn_v4", "clip-walking-root-key10", open(walk_sgn, "rb").read())
# Revision 3 (every context starting at 1/2) is still read; the loop above writes 4.
r3_sgn = os.path.join(TMP, "walk-r3.sgn")
run("encode", "--codec", "v4", "--v4-revision", "3", "--key-interval", "10", walk_baf, "-o", r3_sgn)
put("sgn_v4", "clip-walking-root-key10-revision-3", open(r3_sgn, "rb").read())

# ---- .pose -------------------------------------------------------------------------


def pstr(s):
    return struct.pack("<H", len(s)) + s.encode()


def pose_file(version, points, frames, people=1, fmt="XYZC", n_frames=None):
    out = struct.pack("<f", version) + struct.pack("<HHHH", 640, 480, 0, 1)
    out += pstr("POSE_LANDMARKS") + pstr(fmt) + struct.pack("<HHH", points, 1, 1)
    out += b"".join(pstr("P%d" % i) for i in range(points)) + struct.pack("<HH", 0, 1) + b"\x00" * 6
    dims = len(fmt) - 1
    nf = frames if n_frames is None else n_frames
    if abs(version - 0.2) < 1e-6:
        out += struct.pack("<fI", 25.0, nf)
    else:
        out += struct.pack("<HH", 25, nf & 0xFFFF)
    if version < 0.05:
        for f in range(frames):
            out += struct.pack("<H", people) + (struct.pack("<h", 0) + struct.pack("<f", 0.5) * ((dims + 1) * points)) * people
    else:
        out += struct.pack("<H", people) + struct.pack("<f", 0.5) * (frames * people * points * (dims + 1))
    return out


for v in (0.0, 0.1, 0.2):
    put("pose", "tiny-v%.1f" % v, pose_file(v, 3, 2))
put("pose", "tiny-v0.0-nobody", pose_file(0.0, 3, 4, people=0))
put("pose", "hostile-frames-v0.2", pose_file(0.2, 3, 1, n_frames=0xFFFFFFFF))
put("pose", "hostile-points", pose_file(0.1, 3, 1)[:30] + b"\xFF\xFF" + pose_file(0.1, 3, 1)[32:])
put("pose", "hostile-empty-frames-v0.0", pose_file(0.0, 2000, 3000, people=0))
sgg = open(os.path.join(ROOT, "samples", "sgg_essen.pose"), "rb").read()
put("pose", "sgg-essen-head", sgg[:3000])

# ---- OpenPose / MMPose JSON --------------------------------------------------------
kp = ", ".join("%d, %d, 0.9" % (i, i) for i in range(25))
put("keypoint_json", "openpose-frame",
    '{"version":1.3,"people":[{"person_id":[-1],"pose_keypoints_2d":[%s],'
    '"hand_left_keypoints_2d":[],"hand_right_keypoints_2d":[1,2,0.5]}]}' % kp)
put("keypoint_json", "openpose-nobody", '{"version":1.3,"people":[]}')
inst = '{"keypoints":[%s],"keypoint_scores":[%s]}' % (
    ",".join("[%d.5,%d]" % (i, i) for i in range(133)), ",".join("0.8" for _ in range(133)))
put("keypoint_json", "mmpose-2-frames", '[{"frame_id":0,"instances":[%s]},{"frame_id":1,"instances":[]}]' % inst)
put("keypoint_json", "mmpose-bad-count", '[{"frame_id":0,"instances":[{"keypoints":[[1,2]],"keypoint_scores":[1]}]}]')
put("keypoint_json", "hostile-many-frames", "[" + ",".join(['{"instances":[]}'] * 500) + "]")
put("keypoint_json", "deep-nesting", "[" * 5000)

# ---- import (the whole pipeline: detection, readers, retargeting, fitting) ---------
# Inputs that import: the readers' seeds above that parse, and small files of
# each format with a plausible signer, so that mutations reach the fitting.
for src, name in (("bvh", "signts-78-2-frames"), ("bvh", "small"), ("pose", "tiny-v0.2"),
                  ("keypoint_json", "openpose-frame"), ("keypoint_json", "mmpose-2-frames")):
    with open(os.path.join(OUT, src, name), "rb") as f:
        put("import", src + "-" + name, f.read())
# A Mixamo-named humanoid in a T-pose, three frames, Y-up and its Z-up twin.
def joint(name, off, kids, depth, end=None):
    ind = "  " * depth
    s = "%s%s %s\n%s{\n%s  OFFSET %g %g %g\n%s  CHANNELS 3 Zrotation Xrotation Yrotation\n" % (
        ind, "JOINT", name, ind, ind, off[0], off[1], off[2], ind)
    for k in kids:
        s += k(depth + 1)
    if not kids:
        e = end or (0, 5, 0)
        s += "%s  End Site\n%s  {\n%s    OFFSET %g %g %g\n%s  }\n" % (ind, ind, ind, e[0], e[1], e[2], ind)
    return s + ind + "}\n"
def arm(side, x):
    hand = lambda d: joint("mixamorig:%sHand" % side, (26 * x, 0, 0), [
        lambda d2, f=f: joint("mixamorig:%sHand%s1" % (side, f), (9 * x, 0, 1), [], d2, (3 * x, 0, 0))
        for f in ("Thumb", "Index", "Middle", "Ring", "Pinky")], d)
    fore = lambda d: joint("mixamorig:%sForeArm" % side, (29 * x, 0, 0), [hand], d)
    up = lambda d: joint("mixamorig:%sArm" % side, (15 * x, 2, -2), [fore], d)
    return lambda d: joint("mixamorig:%sShoulder" % side, (2.5 * x, 10, 2), [up], d)
head = lambda d: joint("mixamorig:Head", (0, 10, 0), [], d, (0, 20, 0))
neck = lambda d: joint("mixamorig:Neck", (0, 13, 0), [head], d)
spine = lambda d: joint("mixamorig:Spine", (0, 10, 0), [neck, arm("Left", 1), arm("Right", -1)], d)
body = spine(1)
rig = ("HIERARCHY\nROOT mixamorig:Hips\n{\n  OFFSET 0 100 0\n"
       "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n" + body + "}\n")
n_ch = 6 + 3 * rig.count("JOINT")
frames = ["0 100 0" + " 0" * (n_ch - 3), "1 100 0" + " 10" * (n_ch - 3), "2 101 1" + " -20" * (n_ch - 3)]
mixamo = rig + "MOTION\nFrames: 3\nFrame Time: 0.04\n" + "\n".join(frames) + "\n"
put("import", "bvh-mixamo-3-frames", mixamo)
zup = []
signs = []
for line in mixamo.splitlines():
    w = line.split()
    if w and w[0] == "OFFSET":
        x, y, z = map(float, w[1:4])
        zup.append(line[: len(line) - len(line.lstrip())] + "OFFSET %g %g %g" % (x, -z, y))
    elif w and w[0] == "CHANNELS":
        names = []
        for c in w[2:]:
            names.append({"X": "X", "Y": "Z", "Z": "Y"}[c[0].upper()] + c[1:])
            signs.append(-1 if c[0].upper() == "Z" else 1)
        zup.append(line[: len(line) - len(line.lstrip())] + "CHANNELS %s %s" % (w[1], " ".join(names)))
    elif len(w) == n_ch and all(c.lstrip("-").replace(".", "").isdigit() for c in w):
        zup.append(" ".join("%g" % (float(v) * s) for v, s in zip(w, signs)))
    else:
        zup.append(line)
put("import", "bvh-mixamo-z-up", "\n".join(zup) + "\n")
# A signer facing the camera: OpenPose BODY_25, MMPose COCO-17, AlphaPose COCO-17.
coco = [(500, 200), (520, 185), (480, 185), (540, 195), (460, 195), (590, 300), (410, 300), (600, 420),
        (400, 420), (580, 520), (400, 320), (560, 600), (440, 600), (560, 750), (440, 750), (560, 900), (440, 900)]
b25 = [(500, 200), (500, 300), (410, 300), (400, 420), (400, 320), (590, 300), (600, 420), (580, 520), (500, 600),
       (440, 600), (440, 750), (440, 900), (560, 600), (560, 750), (560, 900), (480, 185), (520, 185), (460, 195),
       (540, 195)] + [(500, 950)] * 6
hand = [(400 + 5 * (i % 5), 300 - 6 * i) for i in range(21)]
put("import", "openpose-signer", '{"people":[{"pose_keypoints_2d":[%s],"hand_right_keypoints_2d":[%s]}]}' % (
    ",".join("%d,%d,0.9" % p for p in b25), ",".join("%d,%d,0.8" % p for p in hand)))
put("import", "mmpose-coco17", "[" + ",".join(
    '{"frame_id":%d,"instances":[{"keypoints":[%s],"keypoint_scores":[%s]}]}' % (
        f, ",".join("[%d,%d]" % (x + f, y) for x, y in coco), ",".join("0.9" for _ in coco)) for f in range(3)) + "]")
put("import", "alphapose-coco17", "[" + ",".join(
    '{"image_id":"%d.jpg","category_id":1,"keypoints":[%s],"score":2.5}' % (
        f, ",".join("%d,%d,0.9" % (x, y + f) for x, y in coco)) for f in (0, 1, 3)) + "]")
