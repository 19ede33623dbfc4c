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


def test_motion_jitter_tells_smooth_motion_from_a_tracker(tmp_path):
    """scripts/motion-jitter.py (docs/codecs.md): the generator's smooth hands stay
    under the 1 mm tolerance, the bundled tracker clip's hands are well over it."""
    import json

    import signts

    smooth = tmp_path / "smooth.baf"
    signts.write_baf(str(smooth), signts.generate(seconds=2.0, seed=3))
    script = SOURCE / "scripts" / "motion-jitter.py"
    r = run(script, "--json", smooth, SOURCE / "samples" / "sgg_essen.pose")
    assert r.returncode == 0, r.stderr
    clips = json.loads(r.stdout)["clips"]
    hands = [max(c["groups"][g]["jitter_mm"] for g in ("left_hand", "right_hand")) for c in clips]
    assert hands[0] < 1.0 < 1.5 < hands[1]
    assert clips[1]["groups"]["face"]["jitter_mm"] > clips[0]["groups"]["face"]["jitter_mm"]
    r = run(script, SOURCE / "samples" / "broadcast_cbr.ts")
    assert r.returncode == 1 and r.stderr.count("\n") == 1 and "broadcast_cbr.ts" in r.stderr
