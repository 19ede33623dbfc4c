# SPDX-License-Identifier: MIT
# samples/python/ end to end: .pose -> signed TS -> fingertip plot.
import os
import subprocess
import sys

from conftest import SOURCE


def run(*args):
    return subprocess.run([sys.executable, *map(str, args)], capture_output=True, text=True,
                          env=dict(os.environ, MPLBACKEND="Agg"))


def test_pose_to_ts_then_plot(tmp_path):
    samples = SOURCE / "samples"
    signed = tmp_path / "signed.ts"
    r = run(samples / "python" / "pose_to_ts.py", samples / "sgg_essen.pose", samples / "broadcast_cbr.ts", signed)
    assert r.returncode == 0, r.stderr
    assert "PID 0x" in r.stdout and signed.stat().st_size == (samples / "broadcast_cbr.ts").stat().st_size
    png = tmp_path / "tips.png"
    r = run(samples / "python" / "plot_fingertips.py", signed, png)
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_scripts_report_bad_input(tmp_path):
    samples = SOURCE / "samples"
    r = run(samples / "python" / "plot_fingertips.py", samples / "broadcast_cbr.ts", tmp_path / "x.png")
    assert r.returncode == 1 and r.stderr.startswith("plot_fingertips: ")
    assert not (tmp_path / "x.png").exists()
