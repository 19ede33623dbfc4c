#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""report.bitrate_chart_{png,svg}: the chart of `signts bitrate --plot` for a
real analysed TS (samples/broadcast_cbr.ts with the bundled signing muxed in),
checked as a file. PNG: signature, IHDR size, CRCs, and the decoded pixels
(not blank, grey antialiasing levels, the motion series' colour). SVG: parses
as XML, carries the title, the legend and the budget, draws dashed lines.
Standard library only."""
import json
import pathlib
import struct
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
import zlib

signts, samples, fmt = sys.argv[1], pathlib.Path(sys.argv[2]), sys.argv[3]


def run(*args, ok=(0,)):
    r = subprocess.run([signts, *map(str, args)], capture_output=True, text=True, timeout=90)
    if r.returncode not in ok:
        sys.exit(f"signts {' '.join(map(str, args))}: exit {r.returncode}\n{r.stderr}")
    return r


def png_rows(data):
    """The IHDR fields and the unfiltered rows of an 8-bit RGB PNG."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "no PNG signature"
    pos, chunks = 8, []
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        (crc,) = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])
        assert zlib.crc32(kind + body) == crc, f"bad CRC in {kind}"
        chunks.append((kind, body))
        pos += 12 + n
    assert chunks[0][0] == b"IHDR" and chunks[-1][0] == b"IEND", [c[0] for c in chunks]
    w, h, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", chunks[0][1])
    assert (depth, colour, interlace) == (8, 2, 0), (depth, colour, interlace)
    raw = zlib.decompress(b"".join(b for k, b in chunks if k == b"IDAT"))
    stride, rows, prev = w * 3, [], bytearray(w * 3)
    assert len(raw) == h * (stride + 1)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - 3] if i >= 3 else 0
            b, c = prev[i], prev[i - 3] if i >= 3 else 0
            if f == 1:
                line[i] = (line[i] + a) & 0xFF
            elif f == 2:
                line[i] = (line[i] + b) & 0xFF
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 0xFF
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 0xFF
        rows.append(line)
        prev = line
    return w, h, rows


with tempfile.TemporaryDirectory() as tmp:
    t = pathlib.Path(tmp)
    run("import", "-q", "--fps", "25", samples / "sgg_essen.pose", "-o", t / "essen.baf")
    run("encode", "--codec", "v1", t / "essen.baf", "-o", t / "essen.sgn")
    run("mux", samples / "broadcast_cbr.ts", "--motion", t / "essen.sgn", "-o", t / "signed.ts")
    chart = t / f"chart.{fmt.upper() if fmt == 'png' else fmt}"  # the extension in any case
    r = run("bitrate", t / "signed.ts", "--budget", "motion=200k", "--json", "--plot", chart, ok=(0, 1))
    report = json.loads(r.stdout)
    motion = [p for p in report["pids"] if p["kind"] == "motion"]
    assert len(motion) == 1, report["pids"]
    timed = [p for p in report["pids"] if p["kind"] != "null"]
    assert chart.is_file(), "no chart written"
    assert not list(t.glob(".*tmp*")), "a temporary file was left"

    if fmt == "png":
        w, h, rows = png_rows(chart.read_bytes())
        assert w == 1000, w
        # title + plot + axis (534 px) and one legend row per PID plus the key
        assert 534 + 21 * 2 <= h <= 534 + 21 * (len(timed) + 1) + 1, (h, len(timed))
        pixels = [tuple(row[i:i + 3]) for row in rows for i in range(0, len(row), 3)]
        white = sum(p == (255, 255, 255) for p in pixels)
        grey = sum(p[0] == p[1] == p[2] and 40 < p[0] < 215 for p in pixels)
        assert 0.5 * len(pixels) < white < 0.98 * len(pixels), white / len(pixels)
        assert grey > 500, f"{grey} grey pixels: no antialiased text"
        palette = [(31, 119, 180), (214, 39, 40), (44, 160, 44), (255, 127, 14), (148, 103, 189)]
        coloured = {c: sum(p == c for p in pixels) for c in palette}
        assert sum(v > 150 for v in coloured.values()) >= 2, coloured  # two or more PIDs drawn
        # A wrong extension is a usage error naming the file, before any work.
        bad = run("bitrate", t / "signed.ts", "--plot", t / "chart.jpg", ok=(2,))
        assert "chart.jpg" in bad.stderr and ".png or .svg" in bad.stderr, bad.stderr
        assert not (t / "chart.jpg").exists()
    else:
        root = ET.parse(chart).getroot()
        ns = "{http://www.w3.org/2000/svg}"
        assert root.tag == ns + "svg", root.tag
        assert float(root.get("width").rstrip("pt")) == 1000, root.get("width")
        title = root.find(ns + "title").text
        desc = root.find(ns + "desc").text
        assert title == "Bitrate of signed.ts", title
        lines = desc.splitlines()
        assert len(lines) == len([p for p in timed if p["kbps_avg"] >= 0]) or len(lines) >= 2, lines
        m = next(x for x in lines if x.startswith("0x%04X motion" % motion[0]["pid"]))
        assert "average %.1f kbit/s" % motion[0]["kbps_avg"] in m, (m, motion[0])
        assert "peak %.1f kbit/s in " % motion[0]["kbps_max"] in m, (m, motion[0])
        assert "budget 200.0 kbit/s" in m, m
        dashed = [e for e in root.iter() if "stroke-dasharray" in (e.get("style") or "") + "".join(e.keys())]
        assert len(dashed) >= 2, "no dashed budget or average line"
        glyphs = [e for e in root.iter() if e.tag == ns + "use"]
        assert len(glyphs) > 100, f"{len(glyphs)} glyphs: the text is missing"
print(f"chart {fmt} ok")
