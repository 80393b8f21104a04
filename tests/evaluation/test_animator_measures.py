"""The animator's measures (evaluation/animator.py) on constructed motions whose answers are known
by hand, and the feet found from the hierarchy whatever the joints are called."""

from __future__ import annotations

import re
import zlib
from pathlib import Path

import numpy as np
import pytest

from lsopa_cli.evaluation import animator, metrics
from lsopa_cli.evaluation.pairs import measure_motion
from lsopa_cli.formats.bvh import read_bvh
from lsopa_cli.motion_ops import yaw_matrix
from lsopa_cli.skeleton import foot_joints, joint_positions

ROOT = Path(__file__).resolve().parents[2]
FPS = 30.0


def _turned(p, angle, shift):
    """Poses [F, J, 3] turned by `angle` about +Y through the origin, then moved by `shift`."""
    return np.einsum("ij,fkj->fki", yaw_matrix(angle), p) + np.asarray(shift, dtype=float)


# --- novelty ---------------------------------------------------------------------------------------


def _novelty_motion(transition_poses, n_clip=60, angle_b=0.0):
    """A holds pose P, B holds pose Q (4 joints, root at 90 cm); the transition's poses are given.
    Returns (positions, headings, t0, t1). B (and the transition) can be turned by `angle_b`."""
    P = np.array([[0, 90, 0], [10, 50, 0], [-10, 50, 0], [0, 150, 0]], dtype=float)
    V = np.array([0.0, 0.0, 30.0])                    # Q: every joint but the root 30 cm forward
    Q = P.copy()
    Q[1:] += V
    a = np.repeat(P[None], n_clip, 0)
    t = np.asarray(transition_poses(P, Q), dtype=float)
    b = np.repeat(Q[None], n_clip, 0)
    move = [50.0, 0.0, 20.0]
    t, b = _turned(t, angle_b, move), _turned(b, angle_b, move)
    pos = np.concatenate([a, t, b])
    head = np.concatenate([np.zeros(n_clip), np.full(len(t) + n_clip, angle_b)])
    return pos, head, n_clip, n_clip + len(t)


def _lerp(P, Q, k=21):
    s = np.arange(1, k + 1) / (k + 1)
    return P[None] + s[:, None, None] * (Q - P)[None]


def test_novelty_of_an_interpolation_is_at_most_one():
    # A linear interpolation of joint positions between A's last and B's first pose: each frame's
    # nearest clip pose is the nearer end, at most half their distance away; with an odd number of
    # frames the middle one is exactly half-way: ratio 1 (A holds still: its own novelty is 0).
    pos, head, t0, t1 = _novelty_motion(_lerp)
    assert animator.novelty_ratio(pos, head, t0, t1, FPS) == pytest.approx(1.0)
    # the same when B (and the transition) face another way and stand elsewhere: the poses are
    # root-relative and heading-aligned
    pos, head, t0, t1 = _novelty_motion(_lerp, angle_b=np.radians(120))
    assert animator.novelty_ratio(pos, head, t0, t1, FPS) == pytest.approx(1.0)
    # an even number of frames never reaches the middle: under 1
    pos, head, t0, t1 = _novelty_motion(lambda P, Q: _lerp(P, Q, 20))
    assert animator.novelty_ratio(pos, head, t0, t1, FPS) < 1.0


def test_novelty_of_an_invented_pose():
    # The transition holds a pose as far beyond B as B is from A: its nearest clip pose is Q at
    # d(P, Q), twice the interpolation's half-way distance: ratio 2.
    pos, head, t0, t1 = _novelty_motion(lambda P, Q: np.repeat((2 * Q - P)[None], 10, 0))
    assert animator.novelty_ratio(pos, head, t0, t1, FPS) == pytest.approx(2.0)


def test_novelty_allows_for_how_new_As_own_poses_are():
    # A moves its hands: over its last 0.5 s the hand joints drift 6 cm past anything of the 1.5 s
    # before (mean over 4 joints: 2 of them 6 cm away -> 3 cm). The transition holds B's pose
    # 9 cm (mean) past B. Denominator: half of d(A's last, B's first) + 3 cm.
    P = np.array([[0, 90, 0], [10, 50, 0], [-10, 50, 0], [0, 150, 0]], dtype=float)
    n = 60
    a = np.repeat(P[None], n, 0)
    tail = int(0.5 * FPS)
    a[n - tail:, 1:3, 0] += np.linspace(0, 6, tail)[:, None] * np.array([1, -1])   # hands apart
    last = a[-1]
    Q = last.copy()
    Q[3, 1] += 24.0                                   # B: the head 24 cm up -> d(last, Q) = 6 cm
    far = Q.copy()
    far[3, 1] += 36.0                                 # 36 cm past B's head: 9 cm mean
    b = np.repeat(Q[None], n, 0)
    pos = np.concatenate([a, np.repeat(far[None], 10, 0), b])
    got = animator.novelty_ratio(pos, np.zeros(len(pos)), n, n + 10, FPS)
    assert got == pytest.approx(9.0 / (0.5 * 6.0 + 3.0))


# --- legs ------------------------------------------------------------------------------------------


def test_segment_distance_cases():
    d = animator.segment_distance
    z = np.zeros(3)
    # parallel vertical segments 20 cm apart
    assert d(z, [0, -40, 0], [20, 0, 0], [20, -40, 0]) == pytest.approx(20.0)
    # crossing skew segments: x-axis at y=0 and z-axis at y=3 -> 3 cm
    assert d([-5, 0, 0], [5, 0, 0], [0, 3, -5], [0, 3, 5]) == pytest.approx(3.0)
    # the closest points of the lines lie outside a segment: end point to segment
    assert d([0, 0, 0], [1, 0, 0], [4, -1, 0], [4, 1, 0]) == pytest.approx(3.0)
    # touching
    assert d([-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0]) == pytest.approx(0.0)
    # a degenerate (zero-length) segment is a point
    assert d([0, 5, 0], [0, 5, 0], [-1, 0, 0], [1, 0, 0]) == pytest.approx(5.0)


def _legs_motion(closest_x):
    """Knees at x = +-10, ankles at x = +-10 (shins 20 cm apart) in the clips; in the transition's
    middle frame the ankles come to x = +-closest_x."""
    n_clip, n_t = 60, 11
    n = 2 * n_clip + n_t
    p = np.zeros((n, 5, 3))
    p[:, 0] = [0, 90, 0]
    p[:, 1], p[:, 2] = [10, 50, 0], [10, 10, 0]
    p[:, 3], p[:, 4] = [-10, 50, 0], [-10, 10, 0]
    mid = n_clip + n_t // 2
    p[mid, 2, 0], p[mid, 4, 0] = closest_x, -closest_x
    return p, n_clip, n_clip + n_t


def test_legs_ratio():
    shins = [(1, 2), (3, 4)]
    p, t0, t1 = _legs_motion(2.0)                     # ankles 4 cm apart, the clips' 20 cm
    assert animator.legs_ratio(p, t0, t1, shins, FPS) == pytest.approx(0.2)
    p, t0, t1 = _legs_motion(-3.0)                    # the shins cross: 0
    assert animator.legs_ratio(p, t0, t1, shins, FPS) == pytest.approx(0.0)
    p, t0, t1 = _legs_motion(10.0)                    # as apart as the clips
    assert animator.legs_ratio(p, t0, t1, shins, FPS) == pytest.approx(1.0)
    assert animator.legs_ratio(p, t0, t1, [(1, 2)], FPS) == 1.0       # one leg: nothing to cross
    p[t0:t1, 1:3, 0], p[t0:t1, 3:5, 0] = 30.0, -30.0                  # 60 cm apart in the transition
    assert animator.legs_ratio(p, t0, t1, shins, FPS) == 1.0           # no further from crossing than 1


# --- root dip --------------------------------------------------------------------------------------


def test_root_dip_pct_measures_above_each_clips_ground():
    # A stands on y = 0 with its root at 90..95; B was placed 10 cm higher (its ground at 10), its
    # root at 100..105 (90..95 above its ground). Its lowest above its own ground: 90 for both.
    n_clip, k = 60, 29
    y = np.concatenate([90 + 5 * np.sin(np.arange(n_clip)) ** 2, np.zeros(k),
                        100 + 5 * np.sin(np.arange(n_clip)) ** 2])
    level = np.arange(1, k + 1) / (k + 1) * 10.0      # the ground between the clips' levels
    y[n_clip: n_clip + k] = level + 90.0
    y[n_clip + 14] = level[14] + 84.0                 # one frame 6 cm lower than either clip goes
    p = np.zeros((len(y), 1, 3))
    p[:, 0, 1] = y
    got = animator.root_dip_pct(p, n_clip, n_clip + k, 0.0, 10.0, FPS, height_cm=150.0)
    assert got == pytest.approx(6.0 / 150.0 * 100)
    # within the clips' range: no dip
    p[n_clip + 14, 0, 1] = level[14] + 91.0
    assert animator.root_dip_pct(p, n_clip, n_clip + k, 0.0, 10.0, FPS, 150.0) == 0.0
    # B placed 10 cm under A instead (its ground at -10, the transition's ground between): still
    # no dip, as each clip's root is measured above its own ground (above A's, B's whole take
    # would read as a 10 cm dip)
    lower = p.copy()
    lower[n_clip + k:, 0, 1] -= 20.0
    lower[n_clip: n_clip + k, 0, 1] -= np.arange(1, k + 1) / (k + 1) * 20.0
    assert animator.root_dip_pct(lower, n_clip, n_clip + k, 0.0, -10.0, FPS, 150.0) == pytest.approx(0.0, abs=1e-9)


# --- seams -----------------------------------------------------------------------------------------


def _parabola(n, g=0.1):
    """Two joints moving along x with a constant acceleration g cm/frame^2 (every frame's
    acceleration is g * FPS^2)."""
    f = np.arange(n, dtype=float)
    p = np.zeros((n, 2, 3))
    p[:, 0, 0] = 0.5 * g * f ** 2
    p[:, 1] = p[:, 0] + [0, 50, 0]
    return p


def test_seam_acc_ratio():
    n_clip, k = 60, 30
    t0, t1 = n_clip, n_clip + k
    p = _parabola(2 * n_clip + k)
    assert animator.seam_acc_ratio(p, t0, t1, FPS) == pytest.approx(1.0)   # as smooth as the clips
    # B jumps 0.2 cm at its seam: the acceleration centred on the transition's last frame is
    # g + 0.2 = 0.3 cm/frame^2, three times the clips'
    jump = p.copy()
    jump[t1:, :, 0] += 0.2
    assert animator.seam_acc_ratio(jump, t0, t1, FPS) == pytest.approx(3.0)
    # the same jump at A's seam (the transition's first frame and on): centred on A's last frame
    jump_a = p.copy()
    jump_a[t0:, :, 0] += 0.2
    assert animator.seam_acc_ratio(jump_a, t0, t1, FPS) == pytest.approx(3.0)
    # a jump in the middle of the transition, far from both seams, is not a seam pop
    mid = p.copy()
    mid[t0 + 12:, :, 0] += 0.2
    assert animator.seam_acc_ratio(mid, t0, t1, FPS) == pytest.approx(1.0)


# --- stillness -------------------------------------------------------------------------------------


def test_still_s():
    # Every joint moves 20 cm/s (2/3 cm a frame at 30 fps) except when held. Height 150 cm: still
    # is under 4.5 cm/s. The transition holds frames t0+5..t0+19 (15 equal poses): the first and
    # last of them move at half speed by central differences (10 cm/s), the 13 between are still.
    # B holds 10 frames: 8 still.
    n_clip, k = 60, 40
    t0, t1 = n_clip, n_clip + k
    step = np.full(2 * n_clip + k, 20.0 / FPS)
    step[t0 + 6: t0 + 20] = 0.0                       # frames t0+5..t0+19 equal
    step[t1 + 21: t1 + 30] = 0.0                      # B's frames t1+20..t1+29 equal
    x = np.concatenate([[0.0], np.cumsum(step[1:])])
    p = np.zeros((len(x), 3, 3))
    p[:, :, 0] = x[:, None]
    p[:, 1:, 1] = [50.0, 150.0]
    still, clips = animator.still_s(p, t0, t1, FPS, height_cm=150.0)
    assert still == pytest.approx(13 / FPS)
    assert clips == pytest.approx(8 / FPS)


# --- feet from the hierarchy, whatever the names ---------------------------------------------------


def _renamed_walk(names):
    """The sample walk with its joints renamed by `names` (old name -> new name)."""
    text = (ROOT / "data_samples" / "walk.bvh").read_text()
    return re.sub(r"^(\s*(?:ROOT|JOINT) )(\S+)", lambda m: m.group(1) + names(m.group(2)), text, flags=re.M)


def _sunk(motion, t0, t1, cm):
    """The motion with frames t0..t1-1 lowered by `cm` (a transition that sinks)."""
    motion.root_positions[t0:t1, 1] -= cm / motion.skeleton.unit_cm
    return motion


@pytest.mark.parametrize("rename", [
    lambda n: n.replace("foot", "fuss").replace("toes", "zehen"),        # German
    lambda n: f"j{zlib.crc32(n.encode()) % 99991:05d}",                     # meaningless
])
def test_feet_are_found_whatever_the_joints_are_called(tmp_path, rename):
    t0, t1 = 200, 260
    original = _sunk(read_bvh(ROOT / "data_samples" / "walk.bvh"), t0, t1, 4.0)
    path = tmp_path / "renamed.bvh"
    path.write_text(_renamed_walk(rename))
    renamed = _sunk(read_bvh(path), t0, t1, 4.0)
    assert foot_joints(renamed.skeleton.names) == []            # the name rule sees no feet ...
    assert foot_joints(original.skeleton.names)                  # ... where it saw them before
    want = measure_motion(original, t0, t1, 2.0)
    got = measure_motion(renamed, t0, t1, 2.0)
    assert want["skate_cm"] > 0.05 and want["penetration_pct"] > 1.0   # something to measure
    for key in ("skate_cm", "clips_skate_cm", "penetration_pct", "foot_level_pct", "legs_ratio"):
        assert got[key] == pytest.approx(want[key], rel=1e-9, abs=1e-12), key
    # the name rule's feet on the renamed file: no points, so no skating and no sinking at all
    pos = joint_positions(renamed)[:, foot_joints(renamed.skeleton.names)] * renamed.skeleton.unit_cm
    assert metrics.foot_skating(pos, 0.0) == 0.0 and metrics.penetration_cm(pos, 0.0) == 0.0
