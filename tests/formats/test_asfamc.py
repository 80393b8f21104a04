"""ASF/AMC reader: hand-checked FK on a tiny skeleton, agreement with the BVH conversions of the
same CMU takes, and clear errors on bad input."""

from __future__ import annotations


import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lsopa_cli.errors import InputError
from lsopa_cli.formats.asfamc import load_asfamc, parse_asf
from lsopa_cli.formats.bvh import channels_from_motion, read_bvh, write_bvh
from lsopa_cli.skeleton import global_transforms, joint_positions

# Sections deliberately out of the usual order, comments, limits over two lines, dof subsets.
ASF = """# tiny test skeleton
:version 1.10
:name TEST
:hierarchy
  begin
    root a
    a b
  end
:units
  mass 1.0
  length 0.5
  angle deg
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name a
     direction 0 1 0
     length 2
     axis 0 0 90 XYZ
     dof rx
     limits (-180 180)
  end
  begin
     id 2
     name b
     direction 1 0 0
     length 1
     axis 0 0 0 XYZ
     dof rx rz   # comment after data
     limits (-10 10)
            (-20 20)
  end
"""

AMC = """# test take
:FULLY-SPECIFIED
:DEGREES
1
root 1 2 3 0 0 0
a 90
b 0 0
2
root 1 2 3 0 90 0
a 0
b 0 90
"""


def line_of(text: str, fragment: str) -> int:
    """1-based number of the first line containing fragment."""
    return next(i for i, line in enumerate(text.splitlines(), 1) if fragment in line)


def end_positions(motion):
    """Joint positions [F, J, 3] and the leaf 'b' End Site positions [F, 3]."""
    g_rot, g_pos = global_transforms(motion.skeleton, motion.rotations, motion.root_positions)
    j = motion.skeleton.names.index("b")
    return g_pos, g_pos[:, j] + g_rot[:, j] @ motion.skeleton.end_sites[j]


def test_tiny_skeleton_fk_by_hand(make_file):
    asf = make_file("t/07.asf", ASF)
    m = load_asfamc(make_file("t/07_01.amc", AMC), fps=60)
    sk = m.skeleton
    assert sk.names == ["root", "a", "b"] and list(sk.parents) == [-1, 0, 1]
    assert sk.channels[0][:3] == ("Xposition", "Yposition", "Zposition")
    assert sk.channels[1] == ("Zrotation", "Yrotation", "Xrotation")
    np.testing.assert_allclose(sk.offsets, [[0, 0, 0], [0, 0, 0], [0, 2, 0]])
    assert sk.unit_cm == pytest.approx(2.54 / 0.5) and m.fps == 60
    pos, end = end_positions(m)
    # Frame 1: a's rx=90 about its axis frame C=Rz(90) is a 90 deg turn about global y.
    np.testing.assert_allclose(pos[0], [[1, 2, 3], [1, 2, 3], [1, 4, 3]], atol=1e-12)
    np.testing.assert_allclose(end[0], [1, 4, 2], atol=1e-12)
    # Frame 2: root ry=90, b rz=90: b's bone x -> y (Rz) -> y (Ry).
    np.testing.assert_allclose(end[1], [1, 5, 3], atol=1e-12)
    assert parse_asf(asf).bones["b"].dofs == ("rx", "rz")


def test_radians_crlf_and_frame_without_closing_marker(make_file):
    ref = load_asfamc(make_file("d/07_01.amc", AMC), make_file("d/07.asf", ASF))
    rad_asf = ASF.replace("angle deg", "angle rad").replace("axis 0 0 90", f"axis 0 0 {np.pi / 2!r}")
    rad_amc = AMC.replace(":DEGREES", ":RADIANS").replace("a 90", f"a {np.pi / 2!r}") \
                 .replace("root 1 2 3 0 90 0", f"root 1 2 3 0 {np.pi / 2!r} 0") \
                 .replace("b 0 90", f"b 0 {np.pi / 2!r}")
    m = load_asfamc(make_file("r/07_01.amc", rad_amc, crlf=True), make_file("r/x.asf", rad_asf, crlf=True))
    np.testing.assert_allclose(m.rotations, ref.rotations, atol=1e-12)
    np.testing.assert_allclose(end_positions(m)[1], end_positions(ref)[1], atol=1e-12)


# (text replaced, replacement, message, the bad line as it reads in the file, which occurrence)
BAD_AMC = [
    ("b 0 90", "b 0", "expected 2 values for bone 'b' (dof rx rz), got 1", "b 0", 0),
    ("a 90", "a nan", "non-finite value 'nan' for bone 'a'", "a nan", 0),
    ("b 0 90", "b inf 90", "non-finite value 'inf' for bone 'b'", "b inf 90", 0),
    ("a 90", "a 9O", "expected a number for bone 'a', got '9O'", "a 9O", 0),
    ("root 1 2 3 0 90 0", "root 1 2 3 0 90",
     "expected 6 values for bone 'root' (dof TX TY TZ RX RY RZ), got 5", "root 1 2 3 0 90", 0),
    ("a 0", "zz 0", "expected a frame number or a bone with dofs, got 'zz' (not an ASF bone "
     "with dofs)", "zz 0", 0),
    ("b 0 90", "b 0 90\nb 0 90", "bone 'b' appears twice in frame 2", "b 0 90", 1),
    ("2\n", "3\n", "expected frame number 2, got 3", "3", 0),
    ("1\nroot", "root 1 2 3 0 0 0\n1\nroot", "expected a frame number before data of bone 'root'",
     "root 1 2 3 0 0 0", 0),
]


@pytest.mark.parametrize("old,new,message,bad_line,nth", BAD_AMC)
def test_malformed_amc_names_file_and_line(make_file, old, new, message, bad_line, nth):
    text = AMC.replace(old, new, 1)
    amc = make_file("m/07_01.amc", text)
    make_file("m/07.asf", ASF)
    with pytest.raises(InputError) as err:
        load_asfamc(amc)
    assert err.value.message == message
    assert err.value.path == str(amc)
    assert err.value.line == [i for i, s in enumerate(text.splitlines(), 1) if s == bad_line][nth]
    assert str(err.value) == f"{amc}:{err.value.line}: {message}"


def test_amc_frame_missing_a_bone(make_file):
    amc = make_file("m/07_01.amc", AMC.replace("a 0\n", ""))
    make_file("m/07.asf", ASF)
    with pytest.raises(InputError, match="frame 2 has no line for bone 'a'") as err:
        load_asfamc(amc)
    assert err.value.line == AMC.splitlines().index("2") + 1     # the frame marker


# (text replaced, replacement, message, a fragment of the line the error must name)
BAD_ASF = [
    ("     length 1\n", "", "bone starting here has no 'length'", "id 2"),   # at b's 'begin'
    ("direction 0 1 0", "direction 0 1", "expected 3 values for direction of bone 'a', got 2",
     "direction 0 1"),
    ("length 2", "length nan", "non-finite value for length of bone 'a': 'nan'", "length nan"),
    ("    a b\n", "    a c\n", "unknown bone 'c' in :hierarchy", "a c"),
    ("dof rx rz", "dof rx tz", "unsupported dof tz on bone 'b' (only rx ry rz are supported on "
     "non-root bones)", "dof rx tz"),
    ("axis 0 0 90 XYZ", "axis 0 0 90", "expected an axis order like XYZ, got ''", "axis 0 0 90"),
    ("angle deg", "angle grad", "expected 'angle deg' or 'angle rad'", "angle grad"),
]


@pytest.mark.parametrize("old,new,message,where", BAD_ASF)
def test_malformed_asf_names_file_and_line(make_file, old, new, message, where):
    text = ASF.replace(old, new, 1)
    asf = make_file("s/s.asf", text)
    with pytest.raises(InputError) as err:
        load_asfamc(make_file("s/s_01.amc", AMC), asf)
    assert err.value.message == message and err.value.path == str(asf)
    line = line_of(text, where)
    assert err.value.line == (line - 1 if where == "id 2" else line)


def test_missing_asf_07_01(cmu):
    amc = cmu / "07" / "07_01.amc"
    with pytest.raises(InputError) as err:
        load_asfamc(amc)
    text = str(err.value)
    assert str(amc) in text and str(cmu / "07" / "07.asf") in text
    # The reader names no option (each command names its own: tests/test_hints.py).
    assert "--" not in text
    # The same take reads fine with an ASF given explicitly (CMU ASFs share one topology).
    m = load_asfamc(amc, cmu / "02" / "02.asf")
    assert m.n_frames == 316 and m.skeleton.n_joints == 31


def test_real_amc_missing_value(cmu, make_file):
    lines = (cmu / "01" / "01_01.amc").read_text().splitlines()
    lines = lines[:lines.index("7")]             # frames 1-6
    k = next(i for i, s in enumerate(lines) if s.startswith("lfemur") and i > 40)
    lines[k] = " ".join(lines[k].split()[:3])
    amc = make_file("01/01_01.amc", "\n".join(lines) + "\n")
    make_file("01/01.asf", (cmu / "01" / "01.asf").read_bytes())
    with pytest.raises(InputError) as err:
        load_asfamc(amc)
    assert err.value.message == "expected 3 values for bone 'lfemur' (dof rx ry rz), got 2"
    assert err.value.line == k + 1


def test_crlf_and_lf_real_files(cmu):
    # read times are measured by bench/bench_io.py (make bench), not asserted here
    lf = load_asfamc(cmu / "05" / "05_01.amc")                # LF
    assert lf.n_frames == 598 and lf.fps == 120.0
    m = load_asfamc(cmu / "02" / "02_05.amc")                  # CRLF
    assert m.n_frames == 1854 and np.all(np.isfinite(m.rotations))


def test_01_01_matches_motionbuilder_bvh(cmu):
    """Same take, same 31-joint topology (the BVH joint at the start of each ASF bone)."""
    m = load_asfamc(cmu / "01" / "01_01.amc")
    b = read_bvh(cmu / "01" / "01_01.bvh")
    assert b.n_frames == m.n_frames + 1              # BVH frame 1 is an added T-pose
    assert m.skeleton.same_topology(b.skeleton)
    assert m.skeleton.channels == b.skeleton.channels
    assert m.skeleton.unit_cm == b.skeleton.unit_cm == pytest.approx(2.54 / 0.45)
    # Local rotations agree to the BVH's 4-decimal print precision.
    np.testing.assert_allclose(m.rotations, b.rotations[1:], atol=1e-4)
    # OFFSETs agree except where the conversion collapsed a bone to 0 0 0: the thorax vector
    # (Neck, both shoulders; the README's remark) and the wrist vector (finger base, thumb).
    zero = np.all(b.skeleton.offsets == 0, axis=1) & ~np.all(np.abs(m.skeleton.offsets) < 1e-6, axis=1)
    collapsed = {b.skeleton.names[j] for j in np.flatnonzero(zero)}
    assert collapsed == {"Neck", "LeftShoulder", "RightShoulder", "LeftFingerBase", "LThumb",
                         "RightFingerBase", "RThumb"}
    np.testing.assert_allclose(m.skeleton.offsets[~zero], b.skeleton.offsets[~zero], atol=1e-4)
    for j, site in b.skeleton.end_sites.items():
        np.testing.assert_allclose(m.skeleton.end_sites[j], site, atol=1e-4)
    # Joint positions in cm: with the same bones collapsed in our skeleton, every joint agrees
    # (measured max 0.0005 cm: the BVH's printed root position); a wrong axis/order convention
    # moves limbs by centimetres.
    m.skeleton.offsets[zero] = 0.0
    err = np.linalg.norm(joint_positions(m) * m.skeleton.unit_cm
                         - joint_positions(b)[1:] * b.skeleton.unit_cm, axis=2)
    assert err.max() < 0.01, f"max {err.max():.4f} cm"


# DAZ joint -> ASF bone starting at (about) the same place, found by comparing the two takes.
DAZ_TO_ASF = dict(hip="root", abdomen="upperback", chest="thorax", neck="lowerneck", head="head",
                  rShldr="rhumerus", rForeArm="rradius", rHand="rwrist",
                  lShldr="lhumerus", lForeArm="lradius", lHand="lwrist",
                  rThigh="rfemur", rShin="rtibia", rFoot="rfoot",
                  lThigh="lfemur", lShin="ltibia", lFoot="lfoot")


def test_11_01_matches_daz_bvh(cmu):
    """DAZ conversion: generic skeleton (own bone lengths and rest frames), cm units.

    Joint positions differ by the skeletons' proportions (6-15 cm), so what must agree is the
    motion: each mapped DAZ joint's global orientation equals the ASF bone's global orientation
    times a constant rest-frame offset. Measured: worst joint median 0.9 deg, p95 4.1 deg (the
    DAZ file eases in from its T-pose over BVH frames 2-5 and overshoots over 6-8). Without C·M·C^-1, with inverted M or
    with intrinsic instead of extrinsic angles the worst median is 40-55 deg.
    """
    m = load_asfamc(cmu / "11" / "11_01.amc")
    b = read_bvh(cmu / "11" / "11_01.bvh")
    assert b.n_frames == m.n_frames + 1 and b.skeleton.unit_cm == 1.0
    ga, pa = global_transforms(m.skeleton, m.rotations, m.root_positions)
    gb, pb = global_transforms(b.skeleton, b.rotations[1:], b.root_positions[1:])
    asf_j = {n: j for j, n in enumerate(m.skeleton.names)}
    for daz, asf in DAZ_TO_ASF.items():
        rel = Rotation.from_matrix(np.einsum("fji,fjk->fik", ga[:, asf_j[asf]],
                                             gb[:, b.skeleton.names.index(daz)]))
        dev = np.degrees((rel.mean().inv() * rel).magnitude())
        assert np.median(dev) < 2.0 and np.percentile(dev, 95) < 6.0, (daz, asf)
    # The root orientation is copied exactly.
    np.testing.assert_allclose(ga[:, 0], gb[:, 0], atol=1e-4)
    # Units: the root travels the same distance in cm (measured ratio 0.95).
    path_a = np.linalg.norm(np.diff(pa[:, 0] * m.skeleton.unit_cm, axis=0), axis=1).sum()
    path_b = np.linalg.norm(np.diff(pb[:, 0] * b.skeleton.unit_cm, axis=0), axis=1).sum()
    assert 0.9 < path_b / path_a < 1.1


def test_asfamc_to_bvh_round_trip(cmu, tmp_path):
    m = load_asfamc(cmu / "02" / "02_05.amc")
    rot, root = m.rotations[::10], m.root_positions[::10]
    values = channels_from_motion(m.skeleton, rot, root)
    write_bvh(tmp_path / "02_05.bvh", m.skeleton, values, fps=12.0)
    b = read_bvh(tmp_path / "02_05.bvh")
    assert b.skeleton.names == m.skeleton.names and b.fps == 12.0
    assert b.skeleton.unit_cm == pytest.approx(m.skeleton.unit_cm)     # the unit guess
    np.testing.assert_allclose(joint_positions(b),
                               global_transforms(m.skeleton, rot, root)[1], atol=1e-4)
