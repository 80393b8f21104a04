"""leading_setup_frames: the added T-pose and ease-in at the start of CMU BVH conversions.

Real-take tests use ../shared/data/cmu (the `cmu` fixture) and skip cleanly without it; the
synthetic ones below them need no data.
"""

from __future__ import annotations

import numpy as np
import pytest

from lsopa_cli.config import load_config
from lsopa_cli.formats.asfamc import load_asfamc
from lsopa_cli.formats.bvh import read_bvh
from lsopa_cli.motion_ops import leading_setup_frames
from lsopa_cli.skeleton import global_transforms, joint_positions
from lsopa_cli.stages.ingest import ingest

DAZ = ["10/10_01.bvh", "11/11_01.bvh", "60/60_12.bvh", "94/94_04.bvh"]
DAZ_SETUP = 8                   # T-pose + 4 decaying ease-in frames + 3 overshoot frames


def _positions_cm(motion) -> np.ndarray:
    return joint_positions(motion) * motion.skeleton.unit_cm


def _steps(pos: np.ndarray) -> np.ndarray:
    """Mean over joints of each joint's move relative to the root, frame to next frame [F-1]."""
    rel = pos - pos[:, :1]
    return np.linalg.norm(np.diff(rel, axis=0), axis=2).mean(axis=1)


def _typical(steps: np.ndarray) -> float:
    return float(np.median(steps[10:130]))


# ----------------------------------------------------------------------------- real CMU takes

@pytest.mark.parametrize("name", DAZ)
def test_daz_tpose_ease_in_and_overshoot_are_all_dropped(cmu, name):
    pos = _positions_cm(read_bvh(cmu / name))
    n = leading_setup_frames(pos)
    assert n == DAZ_SETUP
    steps = _steps(pos)
    typical = _typical(steps)
    # The last dropped frame still moves more than the take does (the overshoot settling back)...
    assert steps[n - 1] > 1.5 * typical, (steps[: n + 2], typical)
    # ...and from the first kept frame on, every step is in the clip's normal range.
    assert steps[n: n + 20].max() <= 3.0 * typical, (steps[n: n + 20], typical)
    # The ease-in proper: four steps, each smaller than the one before, all far above normal.
    ease = steps[1:5]
    assert np.all(np.diff(ease) < 0) and ease.min() > 3.0 * typical


def test_daz_frame_rate_header_does_not_matter(cmu):
    """60_12.bvh says 120 fps but is 60: the count is in frames, the same either way."""
    assert leading_setup_frames(_positions_cm(read_bvh(cmu / "60" / "60_12.bvh", fps=60))) == DAZ_SETUP


def test_ingest_drops_the_daz_setup_frames(cmu):
    warnings = []
    data, _ = ingest(str(cmu / "10" / "10_01.bvh"), load_config(None), warn=warnings.append)
    clip = data.to_group()
    assert clip["setup_frames_dropped"] == DAZ_SETUP and clip["first_frame"] == DAZ_SETUP
    assert clip["rotations"].shape[0] == read_bvh(cmu / "10" / "10_01.bvh").n_frames - DAZ_SETUP
    assert len(warnings) == 1 and "first 8 frame(s)" in warnings[0]


def test_motionbuilder_01_01_has_only_its_tpose(cmu):
    """One added T-pose frame (a 21 cm step), then motion right away (0.04-0.07 cm steps)."""
    pos = _positions_cm(read_bvh(cmu / "01" / "01_01.bvh"))
    assert leading_setup_frames(pos) == 1
    steps = _steps(pos)
    assert steps[0] > 5.0 and steps[1:12].max() <= 3.0 * _typical(steps)


@pytest.mark.parametrize("name", ["131/131_01.bvh", "131/131_03.bvh"])
def test_3dsmax_bvh_has_no_setup_frames(cmu, name):
    assert leading_setup_frames(_positions_cm(read_bvh(cmu / name))) == 0


@pytest.mark.parametrize("name", ["01/01_01.amc", "02/02_04.amc", "05/05_06.amc",
                                  "11/11_01.amc", "13/13_29.amc", "60/60_12.amc"])
def test_asfamc_takes_have_no_setup_frames(cmu, name):
    assert leading_setup_frames(_positions_cm(load_asfamc(cmu / name))) == 0


@pytest.mark.parametrize("name, start", [("01/01_01.amc", 1540), ("01/01_01.amc", 1355),
                                         ("02/02_04.amc", 185), ("02/02_04.amc", 95)])
def test_real_fast_motion_right_after_a_tpose_is_kept(cmu, name, start):
    """Jumps that start fast and slow down over several frames, with a T-pose put before them
    (all joints at rest rotation): only the T-pose goes. A rule that took any decaying run of
    steps over 3x the typical step took 2-7 of these real frames too."""
    m = load_asfamc(cmu / name)
    rot, root = m.rotations[start: start + 200], m.root_positions[start: start + 200]
    tpose = np.broadcast_to(np.eye(3), rot.shape[1:]).copy()
    tpose[0] = rot[0, 0]
    pos = global_transforms(m.skeleton, np.concatenate([tpose[None], rot]),
                            np.concatenate([root[:1], root]))[1] * m.skeleton.unit_cm
    assert leading_setup_frames(pos) == 1


# ----------------------------------------------------------------------------- synthetic

J = 20
# Fraction of the way back to the T-pose per frame after it, as measured (in joint angles) on a
# DAZ conversion: an ease-in over frames 1-4, an overshoot past the take over frames 5-7.
DAZ_PROFILE = [0.73, 0.44, 0.18, 0.01, -0.07, -0.06, -0.02]
PLAIN_EASE_IN = [0.73, 0.44, 0.18, 0.05]


def _smooth_motion(n=400, speed=1.0, seed=0) -> np.ndarray:
    """Joints swaying smoothly around a pose while the root walks: [n, J, 3] cm, ~0.2 cm steps."""
    rng = np.random.default_rng(seed)
    base = rng.normal(scale=30.0, size=(J, 3))
    amp = rng.uniform(2.0, 6.0, size=(J, 3))
    phase = rng.uniform(0.0, 2 * np.pi, size=(J, 3))
    t = np.arange(n) / 120.0 * speed
    pos = base + amp * np.sin(np.pi * t[:, None, None] + phase)
    pos[:, 0] = base[0]
    return pos + np.stack([100.0 * t, 90.0 + 0 * t, 0 * t], axis=1)[:, None, :]


def _tpose_like(motion: np.ndarray, seed=1) -> np.ndarray:
    """A pose far from the motion's first one (about 40 cm per joint), root where frame 0's is."""
    rel = motion[0] - motion[0, :1]
    rel = rel + np.random.default_rng(seed).normal(scale=25.0, size=rel.shape)
    rel[0] = 0.0
    return motion[0, :1] + rel


def _with_setup(motion: np.ndarray, profile) -> np.ndarray:
    """A T-pose frame, then the motion's first frames blended toward it by `profile`."""
    tpose = _tpose_like(motion)
    out = motion.copy()
    for k, a in enumerate(profile):
        rel = out[k] - out[k, :1]
        out[k] = out[k, :1] + rel + a * ((tpose - tpose[:1]) - rel)
    return np.concatenate([tpose[None], out])


def test_smooth_motion_has_no_setup_frames():
    assert leading_setup_frames(_smooth_motion()) == 0
    assert leading_setup_frames(_smooth_motion(speed=2.0)) == 0
    assert leading_setup_frames(_smooth_motion()[:2]) == 0           # too short to tell


def test_tpose_alone():
    assert leading_setup_frames(_with_setup(_smooth_motion(), [])) == 1


def test_tpose_then_a_four_frame_decaying_ease_in():
    pos = _with_setup(_smooth_motion(), PLAIN_EASE_IN)
    steps = _steps(pos)
    assert np.all(np.diff(steps[1:5]) < 0) and steps[4] > 3 * _typical(steps)   # decaying
    assert leading_setup_frames(pos) == 5


@pytest.mark.parametrize("speed", [1.0, 2.0])   # 2.0: the same take at 60 fps (steps twice as large)
def test_tpose_ease_in_and_overshoot(speed):
    pos = _with_setup(_smooth_motion(speed=speed), DAZ_PROFILE)
    assert leading_setup_frames(pos) == 8


def test_fast_steady_movement_right_after_the_tpose_is_kept():
    """The take starts with a quick (3 cm a frame, far above its 0.2 cm typical step) but steady
    movement, 40 frames long: it is motion, only the T-pose is set-up."""
    motion = _smooth_motion()
    sweep = np.random.default_rng(2).normal(size=(J, 3))
    sweep[0] = 0.0
    sweep *= 3.0 / np.linalg.norm(sweep, axis=1)[1:].mean() * J / (J - 1)
    k = np.minimum(np.arange(len(motion)), 40)
    motion = motion + k[:, None, None] * sweep
    pos = _with_setup(motion, [])
    assert _steps(pos)[1:40].min() > 10 * _typical(_steps(pos))
    assert leading_setup_frames(pos) == 1


@pytest.mark.parametrize("rate", [0.9, 0.95])
def test_fast_decelerating_movement_right_after_the_tpose_is_kept(rate):
    """A movement that starts at 15x the typical step and slows down 5-10 % a frame (a landing):
    it does not fall into the normal range within max_frames, so it is motion."""
    motion = _smooth_motion()
    direction = np.random.default_rng(3).normal(size=(J, 3))
    direction[0] = 0.0
    direction /= np.linalg.norm(direction, axis=1)[1:].mean() * J / (J - 1)
    speed = 15 * 0.2 * rate ** np.arange(len(motion))
    motion = motion + np.cumsum(speed)[:, None, None] * direction
    pos = _with_setup(motion, [])
    assert leading_setup_frames(pos) == 1


def test_fast_movement_right_after_the_ease_in_is_kept():
    """A kick starting the frame after the ease-in (and its overshoot) has settled: nothing of it
    is dropped, with or without the overshoot."""
    for profile, expected in [(PLAIN_EASE_IN, 5), (DAZ_PROFILE, 8)]:
        motion = _smooth_motion()
        kick = np.random.default_rng(4).normal(size=(J, 3))
        kick[0] = 0.0
        kick /= np.linalg.norm(kick, axis=1)[1:].mean()
        start = len(profile)                     # motion frame = file frame - 1
        t = np.clip(np.arange(len(motion)) - start, 0, None)
        motion = motion + (0.5 * 0.8 * np.minimum(t, 12) ** 2)[:, None, None] * kick
        pos = _with_setup(motion, profile)
        assert _steps(pos)[expected + 3] > 3 * _typical(_steps(pos))   # the kick is well under way
        assert leading_setup_frames(pos) == expected, profile


def test_max_frames_bounds_the_setup():
    pos = _with_setup(_smooth_motion(), DAZ_PROFILE)
    assert leading_setup_frames(pos, max_frames=10) == 8
    # An ease-in that has not settled within max_frames is not taken for one: only the T-pose.
    assert leading_setup_frames(pos, max_frames=4) == 1
