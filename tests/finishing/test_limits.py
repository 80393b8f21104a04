"""Joint rotations of a transition kept within the clips' range (finishing.limits)."""

import numpy as np
from scipy.spatial.transform import Rotation

from lsopa_cli.finishing.limits import clamp_to_clips, mean_rotation
from lsopa_cli.finishing.params import DEFAULT

MARGIN_DEG = DEFAULT.limits_margin_deg


def _about_x(deg):
    return Rotation.from_rotvec(np.outer(np.radians(deg), [1.0, 0.0, 0.0])).as_matrix()


def test_a_joint_bent_past_the_clips_is_clipped_to_range_plus_margin():
    fps, n_a, n_t, n_b = 30.0, 30, 20, 30
    n = n_a + n_t + n_b
    angle = np.concatenate([np.linspace(0, 20, n_a), np.linspace(20, 120, n_t), np.linspace(10, 0, n_b)])
    rot = np.broadcast_to(np.eye(3), (n, 3, 3, 3)).copy()
    rot[:, 1] = _about_x(angle)                      # joint 1: the clips use 0..20 degrees
    rot[:, 0] = _about_x(np.full(n, 170.0))          # the root is never touched
    rot[:, 2] = _about_x(np.full(n, 5.0))            # joint 2 within range: unchanged
    out = clamp_to_clips(rot, n_a, n_a + n_t, fps)
    got = np.degrees(Rotation.from_matrix(out[:, 1]).as_rotvec()[:, 0])
    # the clips' 0..20 about their mean (10), widened by the margin: at most 20 + margin
    assert got[n_a: n_a + n_t].max() <= 20 + MARGIN_DEG + 1e-6
    np.testing.assert_allclose(got[n_a: n_a + n_t], np.minimum(angle[n_a: n_a + n_t], 20 + MARGIN_DEG), atol=1e-6)
    np.testing.assert_array_equal(out[:n_a], rot[:n_a])
    np.testing.assert_array_equal(out[n_a + n_t:], rot[n_a + n_t:])
    np.testing.assert_array_equal(out[:, 0], rot[:, 0])
    np.testing.assert_allclose(out[:, 2], rot[:, 2], atol=1e-12)


def test_mean_rotation_of_symmetric_rotations():
    m = mean_rotation(_about_x(np.array([10.0, 30.0])))
    np.testing.assert_allclose(m, _about_x(np.array([20.0]))[0], atol=1e-12)


def test_a_joint_swinging_through_half_a_turn_from_the_clips_is_clipped_without_a_jump():
    # Joint 1 turns about x from the clips' 0..10 degrees on through 180 (where its plain
    # rotation vector flips from +pi to -pi) to 200 degrees: the clipped rotation must stay
    # continuous, held at the box's edge, not jump to the box's other side.
    fps, n_a, n_t, n_b = 30.0, 30, 40, 30
    n = n_a + n_t + n_b
    angle = np.concatenate([np.linspace(0, 10, n_a), np.linspace(10, 200, n_t), np.linspace(10, 0, n_b)])
    rot = np.broadcast_to(np.eye(3), (n, 2, 3, 3)).copy()
    rot[:, 1] = _about_x(angle)
    out = clamp_to_clips(rot, n_a, n_a + n_t, fps)
    step = np.degrees(Rotation.from_matrix(np.swapaxes(out[1:, 1], -1, -2) @ out[:-1, 1]).magnitude())
    # (the made frames themselves end at 200 degrees and jump back to B's 10: that seam is the
    # input's, so the steps checked are A's last frame into the transition and within it)
    assert step[n_a - 1: n_a + n_t - 1].max() <= (200 - 10) / (n_t - 1) + 1e-6   # never faster than the input
    got = np.degrees(Rotation.from_matrix(out[n_a: n_a + n_t, 1]).as_rotvec()[:, 0])
    assert got.max() <= 10 + MARGIN_DEG + 1e-6 and got[-1] == max(got)


def test_unwrapped_rotation_vectors_are_the_same_rotations_and_continuous():
    from lsopa_cli.finishing.limits import unwrap_rotvecs

    angle = np.radians(np.linspace(150, 250, 11))
    plain = Rotation.from_rotvec(np.outer(angle, [0.0, 0.6, 0.8])).as_rotvec()   # flips past 180
    assert np.abs(np.diff(plain, axis=0)).max() > 1.0
    v = unwrap_rotvecs(plain)
    np.testing.assert_allclose(Rotation.from_rotvec(v).as_matrix(), Rotation.from_rotvec(plain).as_matrix(), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(np.diff(v, axis=0), axis=1), np.radians(10), atol=1e-9)
