#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Receives TS over UDP and compares the arrival time of every PCR packet
with its PCR: the playout timing jitter of `signts relay --realtime` (or any
sender). Prints a JSON report. Standard library only (Debian's python3).

  udp-pcr-jitter.py PORT [--timeout S] [--max-seconds S] [--bind 127.0.0.1]

Arrival times are the kernel's receive timestamps (SO_TIMESTAMPNS, taken when
the datagram reached the socket, so this script's own scheduling does not count);
`user_*` figures repeat the measurement with the time recvmsg() returned.

Deviation of PCR packet i: d_i = (arrival_i - arrival_0) - (PCR_i - PCR_0) / 27 MHz.
Jitter figures are taken about the median deviation (a constant network or
scheduling delay is not jitter): max |d_i - median|, p99, p50, and the
peak-to-peak range. The first PID seen with a PCR is used; a PCR jump (back,
or more than 1 s forward) restarts the reference.
"""
import argparse
import json
import socket
import statistics
import struct
import time

WRAP = (1 << 33) * 300
SO_TIMESTAMPNS = getattr(socket, "SO_TIMESTAMPNS", 35)  # Linux value (asm-generic)


def pcr_of(p):
    if p[0] != 0x47 or not (p[3] & 0x20) or p[4] < 7 or not (p[5] & 0x10):
        return None
    b = p[6:12]
    base = (b[0] << 25) | (b[1] << 17) | (b[2] << 9) | (b[3] << 1) | (b[4] >> 7)
    ext = ((b[4] & 1) << 8) | b[5]
    return base * 300 + ext


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("port", type=int)
    ap.add_argument("--bind", default="127.0.0.1")
    ap.add_argument("--timeout", type=float, default=3.0, help="end after S seconds without a datagram")
    ap.add_argument("--max-seconds", type=float, default=600.0)
    ap.add_argument("--dump", help="write 'pcr_s deviation_ms' per PCR packet to this file")
    a = ap.parse_args()
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
    s.bind((a.bind, a.port))
    s.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
    s.settimeout(a.timeout)
    pid = None
    devs, segments = [], 0
    user_devs = []
    ref = None  # (arrival, unwrapped pcr)
    last_pcr = None
    unwrapped = 0
    datagrams = packets = 0
    first_arrival = last_arrival = None
    start = time.monotonic()
    while time.monotonic() - start < a.max_seconds:
        try:
            data, anc, _, _ = s.recvmsg(65536, socket.CMSG_SPACE(16))
        except socket.timeout:
            break
        user_now = time.time()
        now = user_now
        for level, kind, value in anc:
            if level == socket.SOL_SOCKET and kind == SO_TIMESTAMPNS and len(value) >= 16:
                sec, nsec = struct.unpack("qq", value[:16])
                now = sec + nsec / 1e9
        first_arrival = first_arrival or now
        last_arrival = now
        datagrams += 1
        for o in range(0, len(data) - 187, 188):
            p = data[o:o + 188]
            packets += 1
            this_pid = ((p[1] & 0x1F) << 8) | p[2]
            v = pcr_of(p)
            if v is None:
                continue
            if pid is None:
                pid = this_pid
            if this_pid != pid:
                continue
            if last_pcr is not None:
                step = (v - last_pcr) % WRAP
                if step > 27_000_000:  # back or > 1 s: a new reference
                    ref = None
                else:
                    unwrapped += step
            last_pcr = v
            if ref is None:
                ref = (now, unwrapped, user_now)
                segments += 1
                devs.append([])
                user_devs.append([])
            devs[-1].append((now - ref[0]) - (unwrapped - ref[1]) / 27e6)
            user_devs[-1].append((user_now - ref[2]) - (unwrapped - ref[1]) / 27e6)
    def centred(groups):
        flat = []
        for seg in groups:
            if seg:
                m = statistics.median(seg)
                flat.extend(d - m for d in seg)
        return flat

    flat = centred(devs)
    if a.dump:
        with open(a.dump, "w") as f:
            k = 0
            for seg in devs:
                for _ in seg:
                    f.write(f"{k} {1000 * flat[k]:.3f}\n")
                    k += 1
    absd = sorted(abs(d) for d in flat)
    user_abs = sorted(abs(d) for d in centred(user_devs))

    def pct(q, v=None):
        v = absd if v is None else v
        return v[min(len(v) - 1, int(q * len(v)))] if v else None

    pcr_span = unwrapped / 27e6
    wall = (last_arrival - first_arrival) if first_arrival else 0
    print(json.dumps({
        "datagrams": datagrams,
        "packets": packets,
        "pcr_pid": pid,
        "pcr_packets": len(flat),
        "segments": segments,
        "pcr_span_s": round(pcr_span, 6),
        "arrival_span_s": round(wall, 6),
        "rate_error_percent": round(100 * (wall - pcr_span) / pcr_span, 4) if pcr_span > 0 else None,
        "jitter_max_ms": round(1000 * absd[-1], 3) if absd else None,
        "jitter_p99_ms": round(1000 * pct(0.99), 3) if absd else None,
        "jitter_p50_ms": round(1000 * pct(0.50), 3) if absd else None,
        "jitter_peak_to_peak_ms": round(1000 * (max(flat) - min(flat)), 3) if flat else None,
        "user_jitter_max_ms": round(1000 * user_abs[-1], 3) if user_abs else None,
        "user_jitter_p99_ms": round(1000 * pct(0.99, user_abs), 3) if user_abs else None,
        "clock": "SO_TIMESTAMPNS (CLOCK_REALTIME)",
    }, indent=2))


if __name__ == "__main__":
    main()
