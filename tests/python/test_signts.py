# SPDX-License-Identifier: MIT
# The Python module against the bundled samples and generated clips.
import pathlib

import numpy as np
import pytest

import signts


def test_version_and_codecs():
    assert signts.__version__.count(".") == 2
    # One version, from project() in CMakeLists.txt: the module and the CLI agree.
    import os
    import re
    import subprocess

    cmake = (pathlib.Path(os.environ.get("SIGNTS_SOURCE_DIR", ".")) / "CMakeLists.txt").read_text()
    assert re.search(r"project\(signts VERSION (\S+) ", cmake).group(1) == signts.__version__
    if os.environ.get("SIGNTS_BIN"):
        out = subprocess.run([os.environ["SIGNTS_BIN"], "--version"], capture_output=True, text=True).stdout
        assert out.startswith(f"signts {signts.__version__} ")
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


def test_clip_from_arrays_round_trips_and_refuses_bad_values(tmp_path, clip):
    """A clip built from the arrays another clip gives (local or global) is that clip; it
    encodes, and writes a BAF; bad arrays raise signts.DataError naming [frame, bone]."""
    valid = clip.valid()
    valid[5:9, 2] = False
    for space in ("local", "global"):
        back = signts.Clip.from_arrays(clip.quaternions(space), clip.positions(space), space=space, valid=valid,
                                       fps=clip.rate)
        assert len(back) == len(clip) and back.rate == (25, 1)
        np.testing.assert_allclose(back.quaternions(), clip.quaternions(), atol=1e-5)
        np.testing.assert_allclose(back.positions(), clip.positions(), atol=2e-3)
        assert (back.valid() == valid).all()
    # The defaults are those of quaternions() and positions(): object space.
    same = signts.Clip.from_arrays(clip.quaternions(), clip.positions(), valid=valid)
    np.testing.assert_allclose(same.positions(), clip.positions(), atol=2e-3)
    # Huge but finite quaternions are rotations too.
    big = clip.quaternions("local").astype(np.float64) * 1e200
    np.testing.assert_allclose(signts.Clip.from_arrays(big, space="local").quaternions("local"),
                               clip.quaternions("local"), atol=1e-5)
    # Without positions the joints are the skeleton's; a global rotation is still the one given.
    rest = signts.Clip.from_arrays(clip.quaternions(), space="global", fps=50)
    np.testing.assert_allclose(rest.quaternions(), clip.quaternions(), atol=1e-5)
    assert rest.rate == (50, 1) and dict(rest.meta)["source"].startswith("numpy arrays")
    # Not normalised, lists, an NTSC rate, notes of one's own.
    q = (clip.quaternions("local") * 3.0).tolist()
    mine = signts.Clip.from_arrays(q, fps=29.97, space="local", meta=[("source", "my model")])
    np.testing.assert_allclose(np.linalg.norm(mine.quaternions(), axis=2), 1.0, atol=1e-5)
    assert mine.rate == (30000, 1001) and mine.meta == [("source", "my model")]
    assert len(signts.decode(signts.encode(mine, "v4"))) == len(clip)
    signts.write_baf(str(tmp_path / "mine.baf"), mine)
    assert len(signts.read_baf(str(tmp_path / "mine.baf"))) == len(clip)

    q = clip.quaternions("local")
    zero, nan = q.copy(), q.copy()
    zero[3, 7] = 0
    nan[4, 60, 1] = np.nan
    pos = clip.positions("local")
    pos[2, 9, 0] = np.inf
    bad = [
        (dict(quaternions=zero), r"quaternions\[3, 7\] is zero"),
        (dict(quaternions=nan), r"quaternions\[4, 60\] is not finite"),
        (dict(quaternions=q, positions=pos), r"positions\[2, 9\]"),
        (dict(quaternions=q[:, :10]), r"shape \(frames, 78, 4\), not \(50, 10, 4\)"),
        (dict(quaternions=q, positions=pos[:10]), r"shape \(50, 78, 3\)"),
        (dict(quaternions=q[:0]), "no frames"),
        (dict(quaternions=q, valid=np.ones((50, 3), bool)), r"shape \(50, 4\)"),
        (dict(quaternions=q, fps=0), "fps must be"),
        (dict(quaternions=q, fps=(25, 0)), "two positive integers"),
        (dict(quaternions=q, fps=(30000.5, 1001)), "two integers"),
        (dict(quaternions=q, fps="fast"), "fps must be a number"),
        (dict(quaternions=q, fps=True), "not a bool"),
        (dict(quaternions=q, space="world"), "space must be"),
    ]
    for kwargs, message in bad:
        with pytest.raises(signts.DataError, match=message):
            signts.Clip.from_arrays(**kwargs)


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
    # A binary file's bytes are escaped: the message was empty (not UTF-8).
    binary = tmp_path / "binary.baf"
    binary.write_bytes(b"\xcd\xcc\x1b[31m\x80rest")
    with pytest.raises(signts.Error, match=r"found '\\xcd\\xcc\\x1b\[31m\\x80rest'"):
        signts.read_baf(str(binary))


def test_bad_arguments_raise_instead_of_crashing(tmp_path, samples, clip):
    # generate(-1) and generate(nan) crashed the interpreter, generate(1e12) ran on,
    # parent(10**9) read out of bounds; mux overwrote an input named as its output.
    for seconds in (-1, 0, float("nan"), 1e12):
        with pytest.raises(ValueError, match="seconds must be a number"):
            signts.generate(seconds)
    with pytest.raises(IndexError, match="out of range"):
        signts.BoneSet().parent(10**9)
    with pytest.raises(IndexError):
        signts.BoneSet().parent(-1)
    ts = tmp_path / "in.ts"
    ts.write_bytes((samples / "broadcast_cbr.ts").read_bytes())
    with pytest.raises(signts.Error, match="is the input file"):
        signts.mux(str(ts), clip, str(ts))
    assert ts.read_bytes() == (samples / "broadcast_cbr.ts").read_bytes()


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


def test_import_turns_the_picture_as_asked(samples):
    path = str(samples / "sgg_essen.pose")
    upright = signts.import_motion(path)  # an upright signer: auto leaves it
    assert "upright" not in dict(upright.meta)
    turned = signts.import_motion(path, rotate=180)
    assert dict(turned.meta)["upright"].startswith("180 degrees clockwise (asked for;")
    assert np.abs(turned.positions() - upright.positions()).max() > 100
    with pytest.raises(signts.Error, match="0, 90, 180 or 270"):
        signts.import_motion(path, rotate=45)
    with pytest.raises(ValueError):
        signts.import_motion(path, rotate="sideways")


def _turned_pose(data, quarters):
    """A .pose (v0.1/v0.2) of `data` with its picture turned clockwise by `quarters`
    quarter turns, as a video stored without its rotation: x, y turned, the
    canvas' width and height swapped, MediaPipe's z (relative to the width) kept."""
    import struct

    b = bytearray(data)
    o = 0

    def take(fmt):
        nonlocal o
        v = struct.unpack_from("<" + fmt, b, o)
        o += struct.calcsize("<" + fmt)
        return v

    def skip_str():
        nonlocal o
        (n,) = take("H")
        o += n

    (version,) = take("f")
    w, h, _ = take("HHH")
    (n_comp,) = take("H")
    points, dims = 0, 0
    for _ in range(n_comp):
        skip_str()  # name
        (n,) = take("H")
        dims = max(dims, n - 1)  # format, e.g. XYZC
        o += n
        n_pts, n_limbs, n_colours = take("HHH")
        for _ in range(n_pts):
            skip_str()
        o += 4 * n_limbs + 6 * n_colours
        points += n_pts
    take("fI" if abs(version - 0.2) < 1e-6 else "HH")
    (people,) = take("H")
    frames = (len(b) - o) // (people * points * (dims + 1) * 4)
    xyz = np.frombuffer(bytes(b), dtype="<f4", count=frames * people * points * dims, offset=o)
    xyz = xyz.reshape(frames, people, points, dims).copy()
    x, y = xyz[..., 0].copy(), xyz[..., 1].copy()
    for _ in range(quarters):
        x, y = h - y, x
        w, h = h, w
        if dims > 2:
            xyz[..., 2] *= h / w  # z stays relative to the width MediaPipe saw
    xyz[..., 0], xyz[..., 1] = x, y
    struct.pack_into("<HH", b, 4, w, h)
    b[o : o + xyz.nbytes] = xyz.astype("<f4").tobytes()
    return bytes(b)


def test_a_real_picture_stored_turned_imports_as_the_upright_one(tmp_path, samples):
    # docs/format/import.md 7.1, on real signing: the bundled MediaPipe clip with
    # its picture turned by a quarter, a half and three quarters imports to the
    # same motion as the clip itself, and says how it was turned back.
    src = samples / "sgg_essen.pose"
    upright = signts.import_motion(str(src))
    for quarters in (1, 2, 3):
        path = tmp_path / ("turned%d.pose" % quarters)
        path.write_bytes(_turned_pose(src.read_bytes(), quarters))
        with pytest.warns(signts.Warning, match="turned 90 degrees clockwise|turned 180|turned 270"):
            back = signts.import_motion(str(path))
        meta = dict(back.meta)
        assert meta["upright"].startswith("%d degrees clockwise (auto:" % ((4 - quarters) % 4 * 90)), meta
        np.testing.assert_allclose(back.positions(), upright.positions(), atol=0.01)
        kept = signts.import_motion(str(path), rotate=0)
        assert np.abs(kept.positions() - upright.positions()).max() > 100


def test_mux_inserts_when_too_few_nulls(tmp_path, samples, clip):
    # Decision 0020 addendum: the bundled sample with 49 of every 50 null packets
    # dropped cannot carry v1 in its nulls; 'auto' inserts, and says so.
    data = (samples / "broadcast_cbr.ts").read_bytes()
    kept, nulls = [], 0
    for i in range(0, len(data) - 187, 188):
        p = data[i : i + 188]
        if ((p[1] & 0x1F) << 8 | p[2]) == 0x1FFF:
            nulls += 1
            if (nulls - 1) % 50:
                continue
        kept.append(p)
    few = tmp_path / "few.ts"
    few.write_bytes(b"".join(kept))
    stats = signts.mux(str(few), clip, str(tmp_path / "out.ts"), codec="v1")
    assert stats["mode"] == "insert"
    assert any("under the motion's" in w for w in stats["warnings"]), stats["warnings"]
    assert len(signts.demux(str(tmp_path / "out.ts"))) == len(clip)
    with pytest.raises(signts.Error, match="not enough null packets"):
        signts.mux(str(few), clip, str(tmp_path / "out2.ts"), codec="v1", mode="replace")
    assert not (tmp_path / "out2.ts").exists()


def test_mux_replace_motion_resigns_on_the_same_pid(tmp_path, samples, clip):
    # Re-signing: the motion stream there is taken out and the new one takes its PID.
    once = tmp_path / "once.ts"
    first = signts.mux(str(samples / "broadcast_cbr.ts"), clip, str(once), codec="v1")
    again = signts.mux(str(once), clip, str(tmp_path / "twice.ts"), codec="v4", replace_motion=True)
    assert again["pid"] == first["pid"] and again["replaced_pids"] == [first["pid"]]
    assert not any("already carries" in w for w in again["warnings"]), again["warnings"]
    back = signts.demux(str(tmp_path / "twice.ts"))
    np.testing.assert_allclose(back.positions(), signts.decode(signts.encode(clip, "v4")).positions(), atol=1e-4)
    beside = signts.mux(str(once), clip, str(tmp_path / "beside.ts"), codec="v4")
    assert beside["pid"] != first["pid"] and beside["replaced_pids"] == []


def test_mux_demux_bitrate(tmp_path, samples, clip):
    out = tmp_path / "signed.ts"
    stats = signts.mux(str(samples / "broadcast_cbr.ts"), clip, str(out), codec="v1")
    assert stats["pes_count"] > 0 and stats["nulls_replaced"] == stats["motion_packets"]
    assert stats["mode"] == "replace" and stats["warnings"] == []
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


def test_ts_reader_is_a_context_manager_and_an_iterator(samples):
    path = samples / "broadcast_cbr.ts"
    with signts.TsReader(str(path)) as r:
        assert "open" in repr(r) and not r.closed
        first = r.read()
        rest = list(r)
        assert r.read() is None  # the end stays the end
        assert r.packets_read == 1 + len(rest) == path.stat().st_size // 188
        assert r.last_offset == path.stat().st_size - 188
    assert len(first) == 188 and all(p[0] == 0x47 and len(p) == 188 for p in rest)
    assert r.closed and "closed" in repr(r)
    with pytest.raises(ValueError, match="closed"):
        r.read()
    r.close()  # again: harmless
    with pytest.raises(signts.Error, match="missing.ts"):
        signts.TsReader(str(samples / "missing.ts"))


def test_ts_writer_commits_on_success_and_discards_on_error(tmp_path, samples):
    src = samples / "broadcast_cbr.ts"
    out = tmp_path / "copy.ts"
    with signts.TsReader(str(src)) as r, signts.TsWriter(str(out)) as w:
        for p in r:
            w.write(p)
        assert not out.exists()  # atomic: nothing under the final name before the end
    assert w.committed and "committed" in repr(w) and w.packets_written == r.packets_read
    assert out.read_bytes() == src.read_bytes()

    failed = tmp_path / "failed.ts"
    with pytest.raises(RuntimeError, match="stop"):
        with signts.TsWriter(str(failed)) as w:
            w.write(src.read_bytes()[: 188 * 4])
            raise RuntimeError("stop")
    assert not failed.exists() and "discarded" in repr(w)
    assert sorted(x.name for x in tmp_path.iterdir()) == ["copy.ts"]  # no temporary left

    with signts.TsWriter(str(tmp_path / "bad.ts")) as w:
        with pytest.raises(ValueError, match="188-byte"):
            w.write(b"\x47" * 100)
        with pytest.raises(ValueError, match="sync byte"):
            w.write(b"\x00" * 188)
        assert w.write(src.read_bytes()[:376]) == 2
    with pytest.raises(ValueError, match="closed"):
        w.write(src.read_bytes()[:188])
    with pytest.raises(signts.Error, match="nodir"):
        signts.TsWriter(str(tmp_path / "nodir" / "x.ts"))


def _cli_message(command, *args):
    """The located message the CLI prints for a failing command (stderr minus "signts CMD: error: ")."""
    import os
    import subprocess

    binary = os.environ.get("SIGNTS_BIN")
    if not binary:
        pytest.skip("SIGNTS_BIN not set (ctest sets it)")
    r = subprocess.run([binary, command, *map(str, args)], capture_output=True, text=True, timeout=60)
    assert r.returncode not in (0, 1), r
    line = r.stderr.strip().splitlines()[-1]
    prefix = f"signts {command}: error: "
    assert line.startswith(prefix), line
    return line[len(prefix):]


def test_errors_carry_the_same_located_message_as_the_cli(tmp_path, samples):
    junk = tmp_path / "junk.ts"
    junk.write_bytes(bytes(range(256)) * 8)
    with pytest.raises(signts.Error) as e:
        signts.bitrate(str(junk))
    assert str(e.value) == _cli_message("bitrate", junk)
    assert "junk.ts" in str(e.value)

    bad = tmp_path / "bad.baf"
    bad.write_text("BAF 1\nfps 25/1\nframes 2\nbogus line\n")
    with pytest.raises(signts.Error) as e:
        signts.read_baf(str(bad))
    assert str(e.value) == _cli_message("info", bad)
    assert "bad.baf" in str(e.value)

    with pytest.raises(signts.Error) as e:
        signts.demux(str(samples / "broadcast_cbr.ts"))
    assert str(e.value) == _cli_message("demux", samples / "broadcast_cbr.ts", "-o", tmp_path / "x.baf")


def _documented(obj):
    import re

    doc = (obj.__doc__ or "").strip()
    # pybind11 starts a function's docstring with its signature; a description must follow.
    first, _, rest = doc.partition("\n")
    if re.match(r"^\w+\(.*\)( -> .*)?$", first):
        doc = rest.strip()
    return bool(doc)


def test_every_public_function_class_and_method_has_a_docstring():
    import inspect

    assert _documented(signts)
    missing = []
    for name, obj in vars(signts).items():
        if name.startswith("_") or not (callable(obj) or inspect.isclass(obj)):
            continue
        if not _documented(obj):
            missing.append(name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for m, member in vars(obj).items():
                if m.startswith("_") and m not in ("__enter__", "__exit__", "__iter__", "__next__", "__len__"):
                    continue
                if isinstance(member, property):
                    ok = bool((member.__doc__ or "").strip())
                else:
                    ok = _documented(member)
                if not ok:
                    missing.append(f"{name}.{m}")
    assert missing == []


def test_public_classes_have_a_repr(tmp_path, samples, clip):
    assert repr(clip).startswith("<signts.Clip 50 frames")
    assert repr(clip.bone_set(0)) == "<signts.BoneSet 78 bones, local>"
    with signts.TsReader(str(samples / "broadcast_cbr.ts")) as r:
        assert repr(r).startswith("<signts.TsReader '") and "0 packets read" in repr(r)
    w = signts.TsWriter(str(tmp_path / "x.ts"))
    assert "open, 0 packets written" in repr(w)
    w.discard()


def test_export_pose_and_bvh_come_back_through_import(tmp_path, samples):
    # docs/format/import.md 4, 4.1: the bundled signer as MediaPipe Holistic keypoints and as BVH.
    clip = signts.import_motion(str(samples / "sgg_essen.pose"))
    signts.export_pose(clip, str(tmp_path / "essen.pose"))
    signts.export_bvh(clip, str(tmp_path / "essen.bvh"))
    head = (tmp_path / "essen.pose").read_bytes()[:64]
    assert abs(np.frombuffer(head[:4], "<f4")[0] - 0.2) < 1e-6 and b"POSE_LANDMARKS" in head
    valid = np.asarray(clip.valid())
    both = valid[:, 0] & valid[:, 1]
    back = signts.import_motion(str(tmp_path / "essen.bvh"))  # BVH: the same pose
    d = np.linalg.norm(back.positions() - clip.positions(), axis=-1)
    assert d[both][:, :36].max() < 0.05, d[both][:, :36].max()
    back = signts.import_motion(str(tmp_path / "essen.pose"))  # keypoints: the same hand shapes
    assert back.frame_count == clip.frame_count
    names = clip.bone_names
    for side in ("l_", "r_"):
        hand = [i for i, n in enumerate(names) if n.startswith(side) and n[2:3].isalpha() and n[-1].isdigit()]
        w = names.index(side + "wrist")
        seen = valid[:, 2 if side == "l_" else 3] & np.asarray(back.valid())[:, 2 if side == "l_" else 3]
        span = lambda c: np.linalg.norm(c.positions()[:, hand] - c.positions()[:, [w]], axis=-1)[seen]
        assert seen.sum() > 20 and np.abs(span(back) - span(clip)).max() < 2.0
    with pytest.raises(signts.Error):
        signts.export_pose(clip, str(tmp_path / "no" / "dir.pose"))


def test_v4_options_and_mux_carry_as_the_cli(tmp_path, samples, clip):
    # encode/eval/mux took no v4 options, and mux put one v4 unit in each PES
    # (77 PES for sgg_essen where signts mux packs 27): the module now carries
    # motion by the same rules, byte for byte.
    import os
    import subprocess

    fine = signts.eval(clip, "v4", max_error_mm=0.5)
    coarse = signts.eval(clip, "v4", max_error_mm=2.0)
    assert coarse["v4"]["max_error_mm"] == 2.0 and coarse["v4"]["mode"] == "error"
    assert coarse["es_kbps_total_mean"] < fine["es_kbps_total_mean"]
    assert coarse["es_kbps_total_mean"] > coarse["es_kbps_mean"]  # the headers counted
    rate = signts.eval(clip, "v4", kbps=12.0)
    assert rate["v4"]["mode"] == "rate" and rate["es_kbps_total_mean"] <= 12.0
    assert len(signts.encode(clip, "v4", key_interval=10)) > len(signts.encode(clip, "v4"))
    with pytest.raises(ValueError, match="v4 options"):
        signts.encode(clip, "v1", max_error_mm=2.0)
    # 0 was taken as the default (the CLI refuses it); a tolerance beside a rate was ignored.
    with pytest.raises(ValueError, match="key_interval must be 1..255"):
        signts.encode(clip, "v4", key_interval=0)
    with pytest.raises(ValueError, match="not both"):
        signts.eval(clip, "v4", max_error_mm=2.0, kbps=8.0)
    out = tmp_path / "py.ts"
    r = signts.mux(str(samples / "broadcast_cbr.ts"), clip, str(out), codec="v4")
    assert r["pack_mode"] == "split" and r["pes_count"] < len(clip) / 2
    whole = signts.mux(str(samples / "broadcast_cbr.ts"), clip, str(tmp_path / "w.ts"), codec="v4",
                       pack_mode="whole")
    assert whole["pack_mode"] == "whole"
    with pytest.raises(ValueError, match="pack_mode"):
        signts.mux(str(samples / "broadcast_cbr.ts"), clip, str(tmp_path / "x.ts"), codec="v4", pack_mode="x")
    if os.environ.get("SIGNTS_BIN"):
        baf = tmp_path / "clip.baf"
        signts.write_baf(str(baf), clip)
        cli = tmp_path / "cli.ts"
        subprocess.run([os.environ["SIGNTS_BIN"], "mux", str(samples / "broadcast_cbr.ts"), "--motion", str(baf),
                        "--codec", "v4", "-o", str(cli), "-q"], check=True)
        assert cli.read_bytes() == out.read_bytes()


def test_errors_are_oserror_or_valueerror_with_the_place(tmp_path, samples):
    # Every error was a signts.Error (a RuntimeError) with only a string: a Python
    # user catches FileNotFoundError / OSError for files and ValueError for data.
    missing = tmp_path / "missing.pose"
    with pytest.raises(FileNotFoundError) as e:
        signts.import_motion(missing)  # an os.PathLike, as open() takes
    assert isinstance(e.value, signts.MissingFileError) and isinstance(e.value, signts.Error)
    assert e.value.errno == 2 and e.value.filename == str(missing) and e.value.code == "io"
    assert str(e.value) == str(missing) + ": no such file or directory"
    for call in (lambda: signts.read_baf(tmp_path / "missing.baf"), lambda: signts.demux(tmp_path / "x.ts")):
        with pytest.raises(FileNotFoundError):
            call()
    with pytest.raises(OSError) as e:
        signts.write_baf(tmp_path / "no" / "dir" / "x.baf", signts.generate(1))
    assert isinstance(e.value, signts.FileError)
    bad = tmp_path / "bad.baf"
    bad.write_text("BAF 1\nframes x\n")
    with pytest.raises(ValueError) as e:
        signts.read_baf(bad)
    assert isinstance(e.value, signts.DataError)
    assert e.value.filename == str(bad) and e.value.line is not None and e.value.packet_index is None
    ts = tmp_path / "cut.ts"
    ts.write_bytes(b"\x00" * 5000)
    with pytest.raises(signts.DataError) as e:
        signts.demux(ts)
    assert e.value.code == "not_transport_stream", e.value.code
    # Argument values: ValueError too, and a signts.Error.
    for call in (lambda: signts.encode(signts.generate(1), "v9"), lambda: signts.import_motion(missing, fps=-1),
                 lambda: signts.import_motion(missing, fps=float("nan"))):
        with pytest.raises(signts.DataError):
            call()
    c = signts.generate(1)
    np.testing.assert_array_equal(c.bone_set(-1).transforms(), c.bone_set(len(c) - 1).transforms())
    with pytest.raises(IndexError):
        c.bone_set(-len(c) - 1)


def test_what_the_cli_warns_of_is_a_python_warning(tmp_path):
    # import_motion and encode dropped every warning the command line prints.
    bvh = tmp_path / "take_rightHand.bvh"
    joints, channels = [], 6
    fingers = [["THUMB_CMC_FE", "THUMB_CMC_AA", "THUMB_MCP_FE", "THUMB_IP_FE"]] + [
        [f + "_MCP", f + "_PIP_FE", f + "_DIP_FE"] for f in ("INDEX", "MIDDLE", "RING", "PINKY")]
    text = "HIERARCHY\nROOT WRIST\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    for k, finger in enumerate(fingers):
        for j, name in enumerate(finger):
            text += "JOINT %s\n{\nOFFSET %s\nCHANNELS 3 Zrotation Xrotation Yrotation\n" % (
                name, "%d 8 0" % (2 * k - 4) if j == 0 else "0 3 0")
            channels += 3
        text += "End Site\n{\nOFFSET 0 2 0\n}\n" + "}\n" * len(finger)
    text += "}\nMOTION\nFrames: 3\nFrame Time: 0.04\n" + ("0 0 0 0 0 0" + " 5" * (channels - 6) + "\n") * 3
    bvh.write_text(text)
    with pytest.warns(signts.Warning, match="take_rightHand.bvh: the file gives 25 fps; --source-fps 30 is used"):
        hand = signts.import_motion(bvh, source_fps=30, fixed_root=True, smooth="none")
    assert hand.rate == (30, 1)  # the rate it was captured at, over its Frame Time
    assert "manipnet-right" in dict(hand.meta)["source"]
    # A rate target no tolerance meets: said as `signts encode` says it.
    with pytest.warns(signts.Warning, match="cannot be met"):
        signts.encode(signts.generate(2), "v4", kbps=0.05)
    with pytest.raises(signts.DataError, match="smooth|one-euro"):
        signts.import_motion(bvh, smooth="gauss")
