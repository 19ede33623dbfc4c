#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Plays a TS file into a UDP port in real time and receives what comes back
on another port: the delay of every output packet against the moment its
input packet was sent (the latency a live TS process such as
`signts mux udp://@:P --motion udp://:M -o udp://127.0.0.1:Q` adds).
Standard library only (Debian's python3). Prints a JSON report.

  udp-ts-latency.py FILE.ts SEND_PORT RECV_PORT [--timeout S] [--max-seconds S]

The file goes out 7 packets per datagram, each datagram when its last packet
is due at the file's mean rate (first to last PCR of the first PCR PID; a CBR
file is then sent exactly at its own pace). Output packet i is input packet i
(a process that replaces packets in place, as `signts mux` does without
--insert). Send times are taken just after sendto(); arrivals are the
kernel's receive timestamps (SO_TIMESTAMPNS), both CLOCK_REALTIME.

Figures: delay = arrival of output packet i - send time of input packet i,
over all packets, over the first 0.5 s of the stream ("start") and for the last
packet ("tail"); "burst_max" is the most output packets that arrived within
any 5 ms (the input sends rate x 5 ms of packets in 5 ms).
"""
import argparse
import json
import socket
import struct
import threading
import time

SO_TIMESTAMPNS = getattr(socket, "SO_TIMESTAMPNS", 35)


def pcr_of(p):
    if p[0] != 0x47 or not (p[3] & 0x20) or p[4] < 7 or not (p[5] & 0x10):
        return None
    b = p[6:12]
    return ((b[0] << 25) | (b[1] << 17) | (b[2] << 9) | (b[3] << 1) | (b[4] >> 7)) * 300 + (((b[4] & 1) << 8) | b[5])


def pct(v, q):
    return v[min(len(v) - 1, int(q * len(v)))] if v else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("file")
    ap.add_argument("send_port", type=int)
    ap.add_argument("recv_port", type=int)
    ap.add_argument("--timeout", type=float, default=4.0, help="receiver: end after S s without a datagram")
    ap.add_argument("--max-seconds", type=float, default=120.0)
    ap.add_argument("--lead", type=float, default=0.5, help="wait S s before sending (the process starts)")
    a = ap.parse_args()
    data = open(a.file, "rb").read()
    pkts = [data[o:o + 188] for o in range(0, len(data) - 187, 188)]
    pid = first = last = None
    for i, p in enumerate(pkts):
        v = pcr_of(p)
        this = ((p[1] & 0x1F) << 8) | p[2]
        if v is None or (pid is not None and this != pid):
            continue
        pid = this
        first = first or (i, v)
        last = (i, v)
    spp = (last[1] - first[1]) / 27e6 / (last[0] - first[0])  # seconds per packet
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
    rx.bind(("127.0.0.1", a.recv_port))
    rx.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
    rx.settimeout(a.timeout)
    arrivals = []
    out_pkts = []
    t_start = time.monotonic()

    def receive():
        while time.monotonic() - t_start < a.max_seconds:
            try:
                d, anc, _, _ = rx.recvmsg(65536, socket.CMSG_SPACE(16))
            except socket.timeout:
                if sent_done.is_set():
                    break
                continue
            now = time.time()
            for level, kind, value in anc:
                if level == socket.SOL_SOCKET and kind == SO_TIMESTAMPNS and len(value) >= 16:
                    sec, nsec = struct.unpack("qq", value[:16])
                    now = sec + nsec / 1e9
            for o in range(0, len(d) - 187, 188):
                arrivals.append(now)
                out_pkts.append(d[o:o + 188])

    sent_done = threading.Event()
    th = threading.Thread(target=receive)
    th.start()
    time.sleep(a.lead)
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sends = [0.0] * len(pkts)
    t0 = time.monotonic()
    late = 0.0
    for d in range(0, len(pkts), 7):
        n = min(7, len(pkts) - d)
        due = t0 + (d + n) * spp
        w = due - time.monotonic()
        if w > 0:
            time.sleep(w)
        else:
            late = max(late, -w)
        tx.sendto(b"".join(pkts[d:d + n]), ("127.0.0.1", a.send_port))
        now = time.time()
        for k in range(d, d + n):
            sends[k] = now
    sent_end = time.time()
    sent_done.set()
    th.join()
    n = min(len(arrivals), len(pkts))
    delays = [arrivals[i] - sends[i] for i in range(n)]
    same = sum(1 for i in range(n) if out_pkts[i] == pkts[i])
    start_n = min(n, int(0.5 / spp))
    srt = sorted(delays)
    start = sorted(delays[:start_n])
    window = max(1, int(0.005 / spp))
    burst = 0
    j = 0
    for i in range(n):  # most arrivals within 5 ms
        while arrivals[i] - arrivals[j] > 0.005:
            j += 1
        burst = max(burst, i - j + 1)
    ms = lambda x: round(1000 * x, 3) if x is not None else None
    print(json.dumps({
        "file": a.file,
        "packets_sent": len(pkts),
        "packets_received": len(arrivals),
        "identical_packets": same,
        "rate_bps": round(188 * 8 / spp),
        "sender_max_late_ms": ms(late),
        "delay_p50_ms": ms(pct(srt, 0.5)),
        "delay_p99_ms": ms(pct(srt, 0.99)),
        "delay_max_ms": ms(srt[-1] if srt else None),
        "start_0_5s_max_ms": ms(start[-1] if start else None),
        "start_0_5s_p50_ms": ms(pct(start, 0.5)),
        "tail_last_packet_ms": ms(delays[-1] if delays else None),
        "tail_after_last_send_ms": ms(arrivals[n - 1] - sent_end if n else None),
        "burst_max_in_5ms": burst,
        "input_packets_per_5ms": window,
    }, indent=2))


if __name__ == "__main__":
    main()
