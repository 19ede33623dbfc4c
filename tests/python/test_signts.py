# SPDX-License-Identifier: MIT
# The Python module against the bundled samples and generated clips.
import numpy as np
import pytest

import signts


def test_version_and_codecs():
    assert signts.__version__.count(".") == 2
    names = signts.codecs()
    assert {"v1", "v2", "v3"} <= set(names)
    assert len(signts.bone_names()) == signts.BONE_COUNT == 78
    h = signts.hierarchy()
    assert h[0] == -1 and all(-1 <= p < i for i, p in enumerate(h))


def test_clip_arrays(clip):
    assert len(clip) == clip.frame_count == 50
    assert clip.rate == (25, 1)
    assert "50 frames" in repr(clip)
    pos = clip.positions()
    assert pos.shape == (50, 78, 3) and pos.dtype == np.float32
    q = clip.quaternions()
    assert q.shape == (50, 78, 4)
    np.testing.assert_allclose(np.linalg.norm(q, axis=2), 1.0, atol=1e-5)
    assert (q[..., 3] >= 0).all()
    valid = clip.valid()
    assert valid.shape == (50, 4) and valid.dtype == np.bool_
    # Global and local differ below the root, and the root agrees.
    local = clip.positions("local")
    np.testing.assert_allclose(local[:, 0], pos[:, 0], atol=1e-5)
    assert not np.allclose(local[:, 20], pos[:, 20])
    with pytest.raises(ValueError):
        clip.positions("world")


def test_bone_set_transforms_match_positions(clip):
    bones = clip.bone_set(10)
    assert bones.space == "local" and len(bones) == 78
    assert bones.hierarchy == clip.hierarchy
    bones.to_global()
    t = bones.transforms()
    assert t.shape == (78, 4, 4)
    np.testing.assert_allclose(t[:, :3, 3], clip.positions()[10], atol=1e-4)
    np.testing.assert_allclose(t[:, 3], np.tile([0, 0, 0, 1], (78, 1)))
    with pytest.raises(IndexError):
        clip.bone_set(50)


def test_baf_round_trip(tmp_path, clip):
    path = tmp_path / "c.baf"
    signts.write_baf(str(path), clip)
    back = signts.read_baf(str(path))
    assert len(back) == len(clip)
    np.testing.assert_allclose(back.positions(), clip.positions(), atol=1e-3)


def test_bad_baf_raises_located_error(tmp_path):
    path = tmp_path / "bad.baf"
    path.write_text("not a baf file\n")
    with pytest.raises(signts.Error) as e:
        signts.read_baf(str(path))
    assert "bad.baf" in str(e.value)
    with pytest.raises(signts.Error, match="missing.baf"):
        signts.read_baf(str(tmp_path / "missing.baf"))


@pytest.mark.parametrize("codec", signts.codecs())
def test_encode_decode_every_codec(clip, codec):
    data = signts.encode(clip, codec)
    assert isinstance(data, bytes) and data[:1] == b"\x01"  # a stream header unit first
    back = signts.decode(data)
    assert len(back) == len(clip)
    err = np.abs(back.positions() - clip.positions()).max()
    # Joints are the end points of their parents: no worse than eval's bone end error.
    assert 0 < err <= signts.eval(clip, codec)["overall"]["end_mm"]["max"] + 0.5
    if codec == "v1":
        assert err < 5.0  # mm: v1 is fine quantisation only


def test_encode_options_change_the_stream(clip):
    a = signts.encode(clip, "v2")
    b = signts.encode(clip, "v2", stddev_threshold=0.2)
    assert len(b) < len(a)
    with pytest.raises(signts.Error):
        signts.encode(clip, "v2", zero_interval=2.0)
    with pytest.raises(signts.Error, match="unknown codec"):
        signts.encode(clip, "v99")
    with pytest.raises(signts.Error):
        signts.decode(b"\x02\x00\x05abc")


def test_eval_dict(clip):
    r = signts.eval(clip, "v1")
    assert r["codec"] == "v1" and r["frames"] == 50
    assert r["es_kbps_mean"] > 0 and r["es_kbps_peak"] >= r["es_kbps_mean"]
    assert set(r["groups"]) == set(signts.GROUPS)
    assert 0 <= r["overall"]["orient_deg"]["max"] < 5


def test_import_pose(samples):
    clip = signts.import_motion(str(samples / "sgg_essen.pose"))
    assert len(clip) > 10
    assert any(k == "source" for k, _ in clip.meta)
    with pytest.raises(signts.Error, match="nothing.pose"):
        signts.import_motion(str(samples / "nothing.pose"))


def test_mux_demux_bitrate(tmp_path, samples, clip):
    out = tmp_path / "signed.ts"
    stats = signts.mux(str(samples / "broadcast_cbr.ts"), clip, str(out), codec="v1")
    assert stats["pes_count"] > 0 and stats["nulls_replaced"] == stats["motion_packets"]
    back = signts.demux(str(out))
    assert len(back) == len(clip)
    pts = back.pts_90k()
    assert all(p is not None for p in pts) and pts[1] - pts[0] == 3600
    np.testing.assert_allclose(back.positions(), signts.decode(signts.encode(clip, "v1")).positions(), atol=1e-4)
    report = signts.bitrate(str(out), budgets=["motion=1M"])
    motion = [p for p in report["pids"] if p["pid"] == stats["pid"]]
    assert len(motion) == 1 and motion[0]["avg_bps"] > 0
    assert report["violations"] == []
    tight = signts.bitrate(str(out), budgets=["motion=1k"])
    assert tight["violations"] and tight["violations"][0]["pid"] == stats["pid"]
    with pytest.raises(signts.Error):
        signts.demux(str(samples / "broadcast_cbr.ts"))  # no motion PID in the original
    with pytest.raises(signts.Error):
        signts.bitrate(str(samples / "sgg_essen.pose"))  # not a transport stream
