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


def smooth_and_tracker_report(tmp_path, name):
    """Runs scripts/NAME --json on the generator's smooth clip and the bundled tracker
    clip; returns the script's path and its "clips"."""
    import json

    import signts

    smooth = tmp_path / "smooth.baf"
    signts.write_baf(str(smooth), signts.generate(seconds=2.0, seed=3))
    script = SOURCE / "scripts" / name
    r = run(script, "--json", smooth, SOURCE / "samples" / "sgg_essen.pose")
    assert r.returncode == 0, r.stderr
    return script, json.loads(r.stdout)["clips"]


def test_motion_jitter_tells_smooth_motion_from_a_tracker(tmp_path):
    """scripts/motion-jitter.py (docs/codecs.md): the generator's smooth hands stay
    under the 1 mm tolerance, the bundled tracker clip's hands are well over it."""
    script, clips = smooth_and_tracker_report(tmp_path, "motion-jitter.py")
    hands = [max(c["groups"][g]["jitter_mm"] for g in ("left_hand", "right_hand")) for c in clips]
    assert hands[0] < 1.0 < 1.5 < hands[1]
    assert clips[1]["groups"]["face"]["jitter_mm"] > clips[0]["groups"]["face"]["jitter_mm"]
    r = run(script, SOURCE / "samples" / "broadcast_cbr.ts")
    assert r.returncode == 1 and r.stderr.count("\n") == 1 and "broadcast_cbr.ts" in r.stderr


def test_motion_predictability_bounds_a_better_predictor(tmp_path):
    """scripts/motion-predictability.py (docs/codecs.md, "What a better codec could still
    win"): a predictor fitted with hindsight does at least as well as hold and constant
    velocity, much better on smooth motion, and little better on a tracker's jitter; --eval
    prints v4's rate at the tolerances it estimates from."""
    import json

    import signts

    script, clips = smooth_and_tracker_report(tmp_path, "motion-predictability.py")
    for c in clips:
        for g in c["groups"].values():
            if g:
                assert g["lpc_pt"] <= g["lpc"] + 1e-3 <= g["causal"] + 2e-3
                assert g["switch"] <= min(g["hold"], g["velocity"]) + 1e-3
                assert g["factor"] >= 1.0
    assert clips[0]["factor"] > 1.6 > 1.4 > clips[1]["factor"] > 1.0
    r = run(script, SOURCE / "samples" / "broadcast_cbr.ts")
    assert r.returncode == 1 and r.stderr.count("\n") == 1 and "broadcast_cbr.ts" in r.stderr
    if not os.environ.get("SIGNTS_BIN"):
        return  # --eval runs the signts binary (ctest sets SIGNTS_BIN)
    tracker = tmp_path / "essen.baf"
    signts.write_baf(str(tracker), signts.import_motion(str(SOURCE / "samples" / "sgg_essen.pose"), fps=25))
    env = dict(os.environ, SIGNTS=os.environ["SIGNTS_BIN"], MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, str(script), "--eval", "--json", str(tracker)], capture_output=True,
                       text=True, env=env)
    assert r.returncode == 0, r.stderr
    c = json.loads(r.stdout)["clips"][0]
    assert 1.0 <= c["slack_mm"] <= 1.5
    assert c["v4_kbps_at_factor"] < c["v4_kbps_1mm"] and c["v4_kbps_slack"] <= c["v4_kbps_1mm"]
