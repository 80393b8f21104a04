"""The blend's gap: B placed by the root rule, and standing on A's ground."""

from pathlib import Path

import numpy as np
import pytest

from lsopa_cli.formats.bvh import read_bvh
from lsopa_cli.motion_ops import heading, yaw_matrix
from lsopa_cli.skeleton import Motion
from lsopa_cli.transition.gap import CARRY_FADE_S, TURN_FADE_S, blend_gap, ground_height, place_b

SAMPLES = Path(__file__).resolve().parents[2] / "data_samples"


def straight_walk(n, fps, speed, yaw_rate=0.0, heading0=0.0):
    """A root-only motion: constant planar speed along its heading, turning at yaw_rate (rad/s)."""
    psi = heading0 + yaw_rate * np.arange(n) / fps
    rot = np.tile(np.eye(3), (n, 1, 1, 1))
    rot[:, 0] = yaw_matrix(psi)
    step = speed / fps * np.stack([np.sin(psi), np.zeros(n), np.cos(psi)], axis=1)
    pos = np.cumsum(step, axis=0) + [0.0, 90.0, 0.0]
    return rot, pos


@pytest.mark.parametrize("n_frames", [59, 119, 239, 479, 8000])
def test_root_rule_stays_sane_for_any_length(n_frames):
    fps = 120.0
    a_rot, a_pos = straight_walk(240, fps, speed=140.0, yaw_rate=0.6)    # 1.4 m/s, 34 deg/s
    b_rot, b_pos = straight_walk(240, fps, speed=20.0, yaw_rate=-0.3)
    a = Motion(None, a_rot, a_pos, fps)
    _, _, path, psi = place_b(a, b_rot, b_pos, n_frames)
    speeds = np.linalg.norm(np.diff(path[:, [0, 2]], axis=0), axis=1) * fps
    assert speeds.max() <= 140.0 * 1.001          # never faster than the faster end
    turning = np.abs(np.diff(psi)).sum()
    # Each end's yaw rate fades within TURN_FADE_S: at most what it carries over that time
    # (the exponential fade integrates to exactly rate * TURN_FADE_S).
    assert turning <= (0.6 + 0.3) * TURN_FADE_S * 1.01
    assert np.ptp(path[:, 1]) <= abs(a_pos[-1, 1] - b_pos[0, 1]) + 1e-9


def test_b_leaves_where_a_ends_at_a_walk_s_speed():
    fps = 120.0
    a_rot, a_pos = straight_walk(240, fps, speed=140.0)
    b_rot, b_pos = straight_walk(240, fps, speed=140.0, heading0=2.0)
    a = Motion(None, a_rot, a_pos, fps)
    rot, pos, path, psi = place_b(a, b_rot, b_pos, 59)
    # Straight on at 1.4 m/s for 60 steps: B starts 70 cm ahead, facing A's way.
    np.testing.assert_allclose(pos[0] - a_pos[-1], [0.0, 0.0, 140.0 * 60 / fps], atol=1e-6)
    assert abs(heading(rot[0, 0]) - heading(a_rot[-1, 0])) < 1e-9


def test_b_on_another_skeleton_height_stands_on_a_s_ground():
    a = read_bvh(SAMPLES / "walk.bvh")
    b = read_bvh(SAMPLES / "swing.bvh")
    lifted = Motion(b.skeleton, b.rotations, b.root_positions + [0.0, 10.0 / b.skeleton.unit_cm, 0.0], b.fps)
    gap = blend_gap(a, lifted, 63)
    ground_a = ground_height(a.skeleton, a.rotations, a.root_positions, a.fps)
    assert abs(ground_height(a.skeleton, gap.b_rotations, gap.b_root, a.fps) - ground_a) < 1e-9
    # The lift is removed entirely: B lands where it would without it.
    plain = blend_gap(a, b, 63)
    np.testing.assert_allclose(gap.b_root, plain.b_root, atol=1e-9)


def test_faded_curve_meets_both_ends_with_their_speeds_and_does_not_overshoot():
    from scipy.spatial.transform import Rotation

    from lsopa_cli.transition.methods.hermite import faded

    fps, k = 120.0, 479                        # a 4 s gap
    rate = 2.0                                 # rad/s about +Y at both ends, rest pose between
    def turning(angles):
        return Rotation.from_rotvec(np.outer(angles, [0, 1, 0])).as_matrix()[:, None]
    a = turning(np.array([-2, -1, 0]) * rate / fps)
    b = turning(0.3 + np.array([0, 1, 2]) * rate / fps)
    roots = np.zeros((3, 3))
    rots, _ = faded(a, roots, b, roots, k, fps, span=1)
    angle = Rotation.from_matrix(rots[:, 0]).as_rotvec()[:, 1]
    # First and last steps carry the ends' own speed (to the curve's second order).
    assert abs((angle[0] - 0.0) * fps - rate) < 0.05 * rate
    assert abs((0.3 - angle[-1]) * fps - rate) < 0.05 * rate
    # It strays at most rate * CARRY_FADE_S beyond the straight span [0, 0.3], whatever the
    # gap's length (a cubic over 4 s would stray rate * T / 4 = 2 rad here, and more for longer).
    reach = rate * CARRY_FADE_S
    assert angle.max() <= 0.3 + reach + 1e-9 and angle.min() >= -reach - 1e-9


def test_a_walk_into_a_long_transition_slows_to_a_stand():
    """4 s between a 1.4 m/s walk and a standing clip: the root goes on for about the carried
    time (CARRY_FADE_S), not the whole 4 s."""
    fps = 120.0
    a_rot, a_pos = straight_walk(240, fps, speed=140.0)
    b_rot, b_pos = straight_walk(240, fps, speed=0.0)
    _, _, path, _ = place_b(Motion(None, a_rot, a_pos, fps), b_rot, b_pos, 479)
    travel = np.linalg.norm(path[-1, [0, 2]] - path[0, [0, 2]])
    assert travel <= 140.0 * CARRY_FADE_S * 1.001
    speeds = np.linalg.norm(np.diff(path[:, [0, 2]], axis=0), axis=1) * fps
    assert speeds[240:].max() < 5.0                    # standing for the second half


def test_blend_gap_carries_the_root_rule_headings_from_a_to_b():
    a = read_bvh(SAMPLES / "walk.bvh")
    b = read_bvh(SAMPLES / "swing.bvh")
    gap = blend_gap(a, b, 63)
    assert gap.headings.shape == (65,)
    assert abs(gap.headings[0] - heading(a.rotations[-1, 0])) < 1e-12
    assert abs(np.angle(np.exp(1j * (gap.headings[-1] - heading(gap.b_rotations[0, 0]))))) < 1e-9
