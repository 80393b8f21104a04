"""Joint rotations of a transition kept within the clips' range (finishing.limits)."""

import numpy as np
from scipy.spatial.transform import Rotation

from lsopa_cli.finishing.limits import MARGIN_DEG, clamp_to_clips, mean_rotation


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
