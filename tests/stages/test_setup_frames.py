"""Set-up frames (lsopa_cli/setup_frames.py): the added T-pose and the ease-in from it that CMU
BVH conversions put before the take, found from the motion.

Each real file states its count and what the frames are. The counts were found from the data, not
from the rule: DAZ file frames 1-7 are the take's frames pulled toward the T-pose by fractions
0.73-0.85, 0.41-0.51, 0.15-0.20, 0, then past the take by 0.04-0.08, 0.04-0.07, 0.02 (the same
profile in all eight files), and from frame 8 on a quadratic through the next frames predicts each
frame to 0.1 cm; for 11_01 and 60_12 the ASF/AMC recording of the take matches BVH frame k+1 to
AMC frame k from frame 8 on (checked below). Only the first frames of each file are read.
"""

from __future__ import annotations

import glob
from pathlib import Path

import numpy as np
import pytest

from lsopa_cli.config import load_config
from lsopa_cli.setup_frames import RULE, frames_needed, leading_setup_frames
from lsopa_cli.skeleton import global_transforms
from lsopa_cli.stages.ingest import ingest
from take_heads import take_head

HEAD = 80          # frames read per file: more than the rule looks at (61)

DAZ_WHY = ("frame 0 a T-pose (arms out, 86 deg from the body), frames 1-4 the ease-in swinging the "
           "arms down toward the take's pose, 5-7 an overshoot past it settling back; the take from frame 8")
SETUP = {
    "10/10_01.bvh": (8, DAZ_WHY),
    "11/11_01.bvh": (8, DAZ_WHY),
    "60/60_12.bvh": (8, DAZ_WHY + " (its header's 120 fps is twice its true rate: the count is in frames)"),
    "94/94_04.bvh": (8, DAZ_WHY + " (this dance starts arms raised, so the ease-in moves less: 3.6 cm steps)"),
    "daz/martial_04.bvh": (8, DAZ_WHY + " (validation take)"),
    "daz/martial_07.bvh": (8, DAZ_WHY + " (validation take)"),
    "daz/indian_07.bvh": (8, DAZ_WHY + " (validation take; the take moves from frame 8 on at once)"),
    "daz/salsa_10.bvh": (8, DAZ_WHY + " (validation take, 60 fps read at 120)"),
    "01/01_01.bvh": (1, "MotionBuilder conversion: frame 0 an added T-pose, the take from frame 1 "
                        "(frame k+1 is AMC frame k)"),
    "131/131_01.bvh": (0, "3dsMax conversion: starts on the take"),
    "131/131_03.bvh": (0, "3dsMax conversion: starts on the take"),
}


def _count(motion) -> int:
    rot, pos = global_transforms(motion.skeleton, motion.rotations, motion.root_positions)
    return leading_setup_frames(pos * motion.skeleton.unit_cm, rot[:, 0])


def _amc_takes(cmu: Path) -> list[str]:
    return sorted(str(Path(p).relative_to(cmu)) for p in glob.glob(str(cmu / "*" / "*.amc"))
                  if (Path(p).parent / f"{Path(p).parent.name}.asf").is_file())


@pytest.mark.parametrize("name", sorted(SETUP))
def test_each_bvh_file_loses_exactly_its_setup_frames(cmu, name):
    count, why = SETUP[name]
    assert _count(take_head(cmu / name, HEAD)) == count, why


def test_the_daz_frames_are_what_the_counts_say(cmu):
    """Independent of the rule: in each DAZ file frame 7 is still off the take's continuation
    (a quadratic through frames 8-13 misses it by 0.4 cm or more) and frame 8 is on it
    (within 0.2 cm of the quadratic through frames 9-14), and the arms come down from the T-pose."""
    for name, (count, _) in SETUP.items():
        if count != 8:
            continue
        m = take_head(cmu / name, HEAD)
        rot, pos = global_transforms(m.skeleton, m.rotations, m.root_positions)
        pose = np.einsum("fji,fkj->fki", rot[:, 0], pos - pos[:, :1]) * m.skeleton.unit_cm

        def miss(k):
            t = np.arange(k + 1, k + 7)
            coef = np.polyfit(t, pose[k + 1: k + 7].reshape(6, -1), 2)
            pred = coef[0] * k * k + coef[1] * k + coef[2]
            return float(np.sqrt(((pose[k].ravel() - pred).reshape(-1, 3) ** 2).sum(1).mean()))

        assert miss(7) > 0.4 and miss(8) < 0.2, (name, miss(7), miss(8))


@pytest.mark.parametrize("bvh, amc", [("11/11_01.bvh", "11/11_01.amc"), ("60/60_12.bvh", "60/60_12.amc")])
def test_daz_setup_ends_where_the_asfamc_take_is_matched(cmu, bvh, amc):
    """The same take in ASF/AMC has no set-up frames. BVH frame k+1 is AMC frame k: with each
    bone's direction (in a hips-and-spine body frame) mapped by one rotation fitted over frames
    30-79, frames 1-3 are 7 deg and more off, 5-6 (the overshoot) 2 deg and more, and frames 8-14
    within 1 deg of where frame 12 is (the retargeting's own offset drifts slowly after that)."""
    b, a = take_head(cmu / bvh, HEAD), take_head(cmu / amc, HEAD)
    bones_b = [("lShldr", "lForeArm"), ("lForeArm", "lHand"), ("rShldr", "rForeArm"), ("rForeArm", "rHand"),
               ("lThigh", "lShin"), ("lShin", "lFoot"), ("rThigh", "rShin"), ("rShin", "rFoot")]
    bones_a = [("lhumerus", "lradius"), ("lradius", "lwrist"), ("rhumerus", "rradius"), ("rradius", "rwrist"),
               ("lfemur", "ltibia"), ("ltibia", "lfoot"), ("rfemur", "rtibia"), ("rtibia", "rfoot")]

    def directions(m, bones, hips, pelvis, neck):
        p = global_transforms(m.skeleton, m.rotations, m.root_positions)[1]
        ix = m.skeleton.names.index
        x = p[:, ix(hips[0])] - p[:, ix(hips[1])]
        y = p[:, ix(neck)] - p[:, ix(pelvis)]
        x /= np.linalg.norm(x, axis=1, keepdims=True)
        z = np.cross(x, y)
        z /= np.linalg.norm(z, axis=1, keepdims=True)
        frame = np.stack([x, np.cross(z, x), z], axis=2)
        d = np.stack([p[:, ix(c)] - p[:, ix(j)] for j, c in bones], axis=1)
        d = np.einsum("fji,fbj->fbi", frame, d)
        return d / np.linalg.norm(d, axis=2, keepdims=True)

    ub = directions(b, bones_b, ("lThigh", "rThigh"), "hip", "neck")[1:]        # BVH frame k+1
    ua = directions(a, bones_a, ("lfemur", "rfemur"), "root", "lowerneck")[: len(ub)]
    residual = []
    for k in range(len(bones_b)):
        h = ua[30:, k].T @ ub[30:, k]
        u, _, vt = np.linalg.svd(h)
        q = vt.T @ np.diag([1, 1, np.sign(np.linalg.det(vt.T @ u.T))]) @ u.T
        residual.append(ub[:, k] - ua[:, k] @ q.T)
    residual = np.stack(residual, axis=1)                                       # [k, bones, 3]
    off = np.degrees(np.linalg.norm(residual - residual[11], axis=2)).mean(axis=1)   # vs BVH frame 12
    assert off[:3].min() > 7.0, off[:10]          # BVH frames 1-3: the ease-in
    assert off[4:6].min() > 2.0, off[:10]         # BVH frames 5-6: the overshoot
    assert off[7:14].max() < 1.0, off[:20]        # BVH frames 8-14: the take


def test_no_real_frame_is_dropped_from_any_asfamc_take(cmu):
    """Every ASF/AMC take starts on its motion (28 takes; the first 80 frames of each)."""
    names = _amc_takes(cmu)
    assert len(names) >= 20
    counts = {n: _count(take_head(cmu / n, HEAD)) for n in names}
    assert all(c == 0 for c in counts.values()), counts


def test_ingest_drops_the_setup_and_says_so_unless_kept(cmu):
    warnings = []
    path = str(cmu / "daz" / "martial_04.bvh")
    clip, _ = ingest(path, load_config(None), warn=warnings.append)
    assert clip.provenance["setup_frames_dropped"] == 8 and clip.provenance["first_frame"] == 8
    assert any("first 8 frame(s)" in w and "--keep-tpose" in w for w in warnings)
    kept, _ = ingest(path, load_config(None), keep_tpose=True, warn=lambda m: None)
    assert kept.motion.n_frames == clip.motion.n_frames + 8


def test_only_the_first_frames_are_read(cmu):
    m = take_head(cmu / "10" / "10_01.bvh", HEAD)
    rot, pos = global_transforms(m.skeleton, m.rotations, m.root_positions)
    pos = pos * m.skeleton.unit_cm
    tail = pos.copy()
    tail[frames_needed():] += 500.0                           # anything after the head is ignored
    assert frames_needed() == RULE.max_frames + RULE.fit_frames + RULE.floor_frames + 1 <= HEAD
    assert leading_setup_frames(tail, rot[:, 0]) == leading_setup_frames(pos, rot[:, 0]) == 8


# ----------------------------------------------------------------------------- synthetic

J = 20


def _smooth_motion(n=120, speed=1.0, seed=0) -> np.ndarray:
    """Joints swaying smoothly about a pose: [n, J, 3] cm, root at joint 0."""
    rng = np.random.default_rng(seed)
    base = rng.normal(scale=30.0, size=(J, 3))
    amp = rng.uniform(2.0, 6.0, size=(J, 3))
    phase = rng.uniform(0.0, 2 * np.pi, size=(J, 3))
    t = np.arange(n) / 120.0 * speed
    pos = base + amp * np.sin(np.pi * t[:, None, None] + phase)
    pos[:, 0] = 0.0
    return pos + 0.01 * rng.normal(size=pos.shape)          # capture noise


def _with_setup(motion: np.ndarray, profile) -> np.ndarray:
    tpose = motion[0] + np.random.default_rng(1).normal(scale=25.0, size=motion[0].shape)
    tpose[0] = 0.0
    out = motion.copy()
    for k, a in enumerate(profile):
        out[k] = out[k] + a * (tpose - out[k])
    return np.concatenate([tpose[None], out])


def _eye(n):
    return np.broadcast_to(np.eye(3), (n, 3, 3))


def test_synthetic_setups():
    plain = _smooth_motion()
    assert leading_setup_frames(plain, _eye(len(plain))) == 0
    tpose = _with_setup(plain, [])
    assert leading_setup_frames(tpose, _eye(len(tpose))) == 1
    assert leading_setup_frames(tpose[:20], _eye(20)) == 0           # too short to tell


def test_a_tpose_then_fast_steady_motion_keeps_the_motion():
    """Right after the T-pose the take sweeps 3 cm a frame for 40 frames: smooth, so motion."""
    motion = _smooth_motion()
    sweep = np.random.default_rng(2).normal(size=(J, 3))
    sweep[0] = 0.0
    motion = motion + (3.0 * np.minimum(np.arange(len(motion)), 40))[:, None, None] * sweep / 1.6
    pos = _with_setup(motion, [])
    assert leading_setup_frames(pos, _eye(len(pos))) == 1
