"""BVH reader/writer: hand-checked FK, validation before bvhio, continuity of written angles,
round trips on real CMU files, units and fps; plus the atomic file writes it relies on."""

from __future__ import annotations

import time

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lsopa_cli.errors import InputError
from lsopa_cli.fileio import sha256_file
from lsopa_cli.formats import bvh as bvh_module
from lsopa_cli.formats.bvh import channels_from_motion, motion_from_channels, read_bvh, write_bvh
from lsopa_cli.skeleton import joint_positions

SMALL = """HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Chest
\t{
\t\tOFFSET 0 10 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 5 0
\t\t}
\t}
\tJOINT Leg
\t{
\t\tOFFSET 2 0 0
\t\tCHANNELS 3 Zrotation Yrotation Xrotation
\t\tJOINT Foot
\t\t{
\t\t\tOFFSET 0 -8 0
\t\t\tCHANNELS 3 Zrotation Yrotation Xrotation
\t\t\tEnd Site
\t\t\t{
\t\t\t\tOFFSET 0 0 3
\t\t\t}
\t\t}
\t}
}
MOTION
Frames: 3
Frame Time: 0.0333333
1 2 3 0 0 0 0 0 0 0 0 90 0 0 0
1 2 3 90 90 0 0 0 0 0 0 0 0 0 0
-1.5 0.25 0 10 -20 30 1 2 3 4 5 6 7 8 9
"""


@pytest.fixture
def no_bvhio(monkeypatch):
    """Make any call into bvhio fail: proves our own validation raised (and cannot hang)."""
    def refuse(*args, **kwargs):
        raise AssertionError("bvhio must not be reached for an invalid file")
    monkeypatch.setattr(bvh_module.bvhio, "readAsBvh", refuse)


def line_no(text: str, line: str, nth: int = 0) -> int:
    return [i for i, s in enumerate(text.splitlines(), 1) if s.strip() == line][nth]


def test_small_file_fk_by_hand(make_file):
    m = read_bvh(make_file("small.bvh", SMALL))
    sk = m.skeleton
    assert sk.names == ["Hips", "Chest", "Leg", "Foot"] and list(sk.parents) == [-1, 0, 0, 2]
    assert sk.rotation_order(0) == "ZXY" and sk.rotation_order(2) == "ZYX"
    assert set(sk.end_sites) == {1, 3} and m.fps == 30.0          # 1/0.0333333 snapped
    assert m.channel_values.dtype == np.float64 and m.channel_values.shape == (3, 15)
    pos = joint_positions(m)
    np.testing.assert_allclose(pos[0], [[1, 2, 3], [1, 12, 3], [3, 2, 3], [3, 2, -5]], atol=1e-12)
    # Root Z=90 then X=90, intrinsic (Rz @ Rx): Chest's (0, 10, 0) -> (0, 0, 10).
    np.testing.assert_allclose(pos[1, 1], [1, 2, 13], atol=1e-12)
    expected = Rotation.from_euler("ZYX", [4, 5, 6], degrees=True).as_matrix()
    np.testing.assert_allclose(m.rotations[2, 2], expected, atol=1e-15)


def test_crlf_and_header_without_spaces_accepted(make_file):
    ref = read_bvh(make_file("lf.bvh", SMALL))
    crlf = read_bvh(make_file("crlf.bvh", SMALL, crlf=True))
    tight = read_bvh(make_file("tight.bvh", SMALL.replace("Frames: 3", "Frames:3")
                               .replace("Frame Time: ", "Frame Time:"), crlf=True))
    for m in (crlf, tight):
        assert m.skeleton.names == ref.skeleton.names and m.fps == ref.fps
        np.testing.assert_array_equal(m.channel_values, ref.channel_values)


FIRST = "1 2 3 0 0 0 0 0 0 0 0 90 0 0 0"
# (text replaced, replacement, message start, the line (stripped) the error must point at)
BAD = [
    ("JOINT Chest\n\t{", "JOINT Chest", "expected '{' alone on the line after JOINT Chest",
     "OFFSET 0 10 0"),
    ("\t}\n}\nMOTION", "\t}\nMOTION", "unbalanced braces: expected '}' closing joint 'Hips'", "MOTION"),
    ("}\nMOTION", "}\n}\nMOTION", "unbalanced braces: '}' after the root joint was closed", "}#-1"),
    (FIRST, FIRST.replace("90", "9x"), "expected a number, got '9x'", FIRST.replace("90", "9x")),
    (FIRST, FIRST[:-2], "expected 15 channel values, got 14", FIRST[:-2]),
    (FIRST, FIRST.replace("90", "nan"), "non-finite channel value 'nan' (column 12)",
     FIRST.replace("90", "nan")),
    (FIRST, FIRST.replace("90", "-inf"), "non-finite channel value '-inf'", FIRST.replace("90", "-inf")),
    ("OFFSET 2 0 0", "OFFSET 2 inf 0", "non-finite value 'inf' for OFFSET of joint 'Leg'",
     "OFFSET 2 inf 0"),
    ("OFFSET 2 0 0", "OFFSET 2 0", "expected 'OFFSET x y z' for joint 'Leg'", "OFFSET 2 0"),
    ("JOINT Leg", "JOINT Left Leg", "expected JOINT followed by a name without spaces", "JOINT Left Leg"),
    ("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 3 Zrotation Xrotation",
     "expected 'CHANNELS n name1 .. name_n' for joint 'Chest'", "CHANNELS 3 Zrotation Xrotation"),
    ("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 3 Xposition Xrotation Yrotation",
     "unsupported: position channels on non-root joint 'Chest'", "CHANNELS 3 Xposition Xrotation Yrotation"),
    ("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 3 Wrotation Xrotation Yrotation",
     "expected distinct channels", "CHANNELS 3 Wrotation Xrotation Yrotation"),
    ("Frames: 3", "Frames: three", "expected 'Frames: n' with n >= 1", "Frames: three"),
    ("Frame Time: 0.0333333", "Frame Time: 0", "expected a positive Frame Time", "Frame Time: 0"),
    ("MOTION\n", "", "expected 'MOTION' after the hierarchy", "Frames: 3"),
    ("HIERARCHY\n", "", "expected 'HIERARCHY' as the first line", "ROOT Hips"),
    (SMALL[SMALL.index("ROOT"):SMALL.index("MOTION")], "", "expected ROOT name, got 'MOTION'", "MOTION"),
    ("-1.5 0.25 0 10 -20 30 1 2 3 4 5 6 7 8 9\n", "-1.5 0.25 0 10 -20 30 1 2 3 4 5 6 7 8 9\n" + FIRST,
     "expected 3 motion lines (Frames: 3), found 4", FIRST + "#1"),
]


@pytest.mark.parametrize("old,new,message,where", BAD)
def test_malformed_bvh_names_file_and_line(make_file, no_bvhio, old, new, message, where):
    assert old in SMALL
    text = SMALL.replace(old, new, 1)
    path = make_file("bad.bvh", text, crlf=True)
    with pytest.raises(InputError) as err:
        read_bvh(path)
    assert err.value.message.startswith(message), err.value.message
    where, _, nth = where.partition("#")
    assert err.value.path == str(path) and err.value.line == line_no(text, where, int(nth or 0))


def test_truncated_bvh_raises_before_bvhio(cmu, make_file, no_bvhio):
    """Fewer motion lines than 'Frames:' says: bvhio would hang forever; we must raise."""
    lines = (cmu / "10" / "10_01.bvh").read_text().splitlines()
    motion = lines.index("MOTION")
    path = make_file("10_01_cut.bvh", "\n".join(lines[:motion + 3 + 100]) + "\n")
    t = time.perf_counter()
    with pytest.raises(InputError) as err:
        read_bvh(path)
    assert time.perf_counter() - t < 2
    assert err.value.message == "expected 802 motion lines (Frames: 802), found 100"
    assert err.value.path == str(path) and err.value.line == motion + 3 + 100


def test_units_and_fps(cmu):
    daz = read_bvh(cmu / "10" / "10_01.bvh")
    assert daz.skeleton.unit_cm == 1.0 and daz.fps == 120.0          # DAZ: cm
    mb = read_bvh(cmu / "131" / "131_01.bvh")
    assert mb.skeleton.unit_cm == pytest.approx(2.54 / 0.45)          # 3dsMax: ASF units
    assert read_bvh(cmu / "131" / "131_01.bvh", unit_cm=2.54).skeleton.unit_cm == 2.54
    salsa = read_bvh(cmu / "60" / "60_12.bvh")
    assert salsa.fps == 120.0                                         # what the header says
    assert read_bvh(cmu / "60" / "60_12.bvh", fps=60).fps == 60.0     # what CMU says
    with pytest.raises(InputError, match="fps must be positive"):
        read_bvh(cmu / "10" / "10_01.bvh", fps=0)


def test_read_10_01(cmu):
    # its read time is measured by bench/bench_io.py (make bench), not asserted here
    m = read_bvh(cmu / "10" / "10_01.bvh")
    assert m.n_frames == 802 and m.skeleton.n_joints == 43


@pytest.mark.parametrize("name", ["10/10_01.bvh", "131/131_01.bvh"])
def test_round_trip_read_write_read(cmu, tmp_path, name):
    m = read_bvh(cmu / name)
    write_bvh(tmp_path / "a.bvh", m.skeleton, m.channel_values, m.fps)
    a = read_bvh(tmp_path / "a.bvh")
    assert a.skeleton.names == m.skeleton.names and a.skeleton.channels == m.skeleton.channels
    assert a.fps == m.fps and set(a.skeleton.end_sites) == set(m.skeleton.end_sites)
    # Equal to print precision (6 decimals); 131_01 has 4 decimals, so it comes back exactly.
    np.testing.assert_allclose(a.channel_values, m.channel_values, rtol=0, atol=5e-7 + 1e-12)
    np.testing.assert_allclose(a.skeleton.offsets, m.skeleton.offsets, rtol=0, atol=5e-7 + 1e-12)
    if name.startswith("131"):
        np.testing.assert_array_equal(a.channel_values, m.channel_values)
    np.testing.assert_allclose(joint_positions(a), joint_positions(m), atol=1e-4)
    # Writing what was read back gives the same bytes (a fixed point) and no '-0'.
    write_bvh(tmp_path / "b.bvh", a.skeleton, a.channel_values, a.fps)
    assert sha256_file(tmp_path / "a.bvh") == sha256_file(tmp_path / "b.bvh")
    text = (tmp_path / "b.bvh").read_text()
    assert " -0 " not in text and "\n-0 " not in text and ".0 " not in text


@pytest.mark.parametrize("name", ["10/10_01.bvh", "131/131_01.bvh"])
def test_channels_from_motion_recovers_rotations_continuously(cmu, name):
    m = read_bvh(cmu / name)
    values = channels_from_motion(m.skeleton, m.rotations, m.root_positions)
    rotations, root = motion_from_channels(m.skeleton, values)
    np.testing.assert_allclose(rotations, m.rotations, atol=1e-9)
    np.testing.assert_array_equal(root, m.root_positions)
    # Continuity: no channel jumps more than 180 deg between frames (the raw 131_01 jumps 339 deg
    # where its angles wrap; its RThumb really turns 171 deg in one frame near frame 237).
    assert np.abs(np.diff(values[:, 6:], axis=0)).max() <= 180.0


def test_channels_from_motion_unwraps_and_switches_branch():
    sk = bvh_module.Skeleton(["r"], np.array([-1]), np.zeros((1, 3)),
                             [("Zrotation", "Yrotation", "Xrotation")])
    n = 200
    # Z spins past 180 twice, Y sweeps through the gimbal-lock 90 up to 170: both must come out
    # as given (the (a+180, 180-b, c+180) branch past 90, multiples of 360 past 180).
    angles = np.stack([np.linspace(0, 700, n), np.linspace(0, 170, n), np.full(n, 10.0)], axis=1)
    rot = Rotation.from_euler("ZYX", angles, degrees=True).as_matrix()[:, None]
    values = channels_from_motion(sk, rot, np.zeros((n, 3)))
    np.testing.assert_allclose(values, angles, atol=1e-6)
    # `previous` continues from frames already written: 360 deg above the canonical solution.
    again = channels_from_motion(sk, rot[:3], np.zeros((3, 3)), previous=np.array([361.0, 0, 9]))
    np.testing.assert_allclose(again, angles[:3] + [360, 0, 0], atol=1e-6)


def test_written_file_read_by_bvhio_gives_same_positions(cmu, tmp_path):
    m = read_bvh(cmu / "10" / "10_01.bvh")
    rot, root = m.rotations[1:61], m.root_positions[1:61]
    write_bvh(tmp_path / "w.bvh", m.skeleton, channels_from_motion(m.skeleton, rot, root), m.fps)
    container = bvh_module.bvhio.readAsBvh(str(tmp_path / "w.bvh"))
    assert container.FrameCount == 60
    layout = container.Root.layout()
    assert [j.Name for j, _, _ in layout] == m.skeleton.names
    # Forward kinematics from bvhio's own (float32, quaternion) keyframes.
    n_frames, n_joints = 60, len(layout)
    g_rot = np.empty((n_frames, n_joints, 3, 3))
    g_pos = np.empty((n_frames, n_joints, 3))
    for joint, j, _ in layout:
        q = [[k.Rotation.x, k.Rotation.y, k.Rotation.z, k.Rotation.w] for k in joint.Keyframes]
        local = Rotation.from_quat(q).as_matrix()
        offset = np.array([list(k.Position) for k in joint.Keyframes])
        p = m.skeleton.parents[j]
        g_rot[:, j] = local if p < 0 else g_rot[:, p] @ local
        g_pos[:, j] = offset if p < 0 else g_pos[:, p] + np.einsum("fij,fj->fi", g_rot[:, p], offset)
    ours = joint_positions(read_bvh(tmp_path / "w.bvh"))
    np.testing.assert_allclose(g_pos, ours, atol=1e-4)     # cm; float32 (measured 1.3e-5)


def test_write_is_deterministic_and_atomic(tmp_path, make_file):
    m = read_bvh(make_file("small.bvh", SMALL))
    write_bvh(tmp_path / "1.bvh", m.skeleton, m.channel_values, 30.0)
    write_bvh(tmp_path / "2.bvh", m.skeleton, m.channel_values, 30.0)
    assert (tmp_path / "1.bvh").read_bytes() == (tmp_path / "2.bvh").read_bytes()
    assert b"\r" not in (tmp_path / "1.bvh").read_bytes()
    bad = m.channel_values.copy()
    bad[1, 3] = np.nan
    with pytest.raises(ValueError):
        write_bvh(tmp_path / "3.bvh", m.skeleton, bad, 30.0)
    assert not (tmp_path / "3.bvh").exists()
