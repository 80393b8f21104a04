"""motion_ops: heading split, resampling, rigid re-placing and the set-up frame detector."""

import numpy as np
from scipy.spatial.transform import Rotation

from test_features import _walk

from lsopa_cli.motion_ops import heading, replace_rigidly, sample, split_heading, yaw_matrix


def test_heading_split_recomposes():
    rots, _, psi, _ = _walk()
    h, tilt = split_heading(rots[:, 0])
    np.testing.assert_allclose(yaw_matrix(h) @ tilt, rots[:, 0], atol=1e-12)
    np.testing.assert_allclose(np.unwrap(h), psi, atol=1e-9)
    np.testing.assert_allclose(heading(tilt), 0.0, atol=1e-12)


def test_sample_hits_frames_exactly_and_slerps_between():
    rots, pos, _, fps = _walk(n=10)
    r, p = sample(rots, pos, fps, np.array([0.0, 3 / fps]))
    np.testing.assert_array_equal(r[1], rots[3])
    r, p = sample(rots, pos, fps, np.array([2.5 / fps]))
    np.testing.assert_allclose(p[0], (pos[2] + pos[3]) / 2)
    mid = Rotation.from_matrix(rots[2, 1]) * Rotation.from_rotvec(
        0.5 * (Rotation.from_matrix(rots[2, 1]).inv() * Rotation.from_matrix(rots[3, 1])).as_rotvec())
    np.testing.assert_allclose(r[0, 1], mid.as_matrix(), atol=1e-10)


def test_replace_rigidly_turns_and_moves_on_the_ground():
    rots, pos, psi, _ = _walk(n=20)
    r, p = replace_rigidly(rots, pos, np.pi / 2, pos[0], np.array([5.0, 99.0, -2.0]))
    np.testing.assert_allclose(p[0], [5.0, pos[0, 1], -2.0])
    np.testing.assert_allclose(p[:, 1], pos[:, 1])
    np.testing.assert_allclose(np.unwrap(heading(r[:, 0])), np.unwrap(psi) + np.pi / 2, atol=1e-9)
    # Distances travelled are unchanged.
    np.testing.assert_allclose(np.linalg.norm(np.diff(p, axis=0), axis=1),
                               np.linalg.norm(np.diff(pos, axis=0), axis=1))


def test_smooth_sample_goes_through_the_frames_without_jolts_between_them():
    # A joint turning on a sine at 30 fps, played at 120 fps. Slerp is exact on the frames but
    # turns at every one of them: its second differences spike there. The Catmull-Rom curve is
    # exact on the frames too and accelerates about as the sine itself does.
    from lsopa_cli.motion_ops import smooth_sample
    t30 = np.arange(31) / 30.0
    angle = 0.8 * np.sin(2 * np.pi * t30)
    rot = Rotation.from_rotvec(np.outer(angle, [1.0, 0, 0])).as_matrix()[:, None]
    root = np.stack([100 * np.sin(2 * np.pi * t30), np.zeros(31), np.zeros(31)], axis=1)
    times = np.arange(4 * 30 + 1) / 120.0
    smooth_rot, smooth_pos = smooth_sample(rot, root, 30.0, times)
    np.testing.assert_allclose(smooth_rot[::4], rot, atol=1e-12)
    np.testing.assert_allclose(smooth_pos[::4], root, atol=1e-12)
    true_acc = 0.8 * (2 * np.pi) ** 2 / 120.0 ** 2                  # largest second difference of the sine
    def acc(r):
        a = Rotation.from_matrix(r[:, 0]).as_rotvec()[:, 0]
        return np.abs(np.diff(a, n=2)).max()
    linear_rot, _ = sample(rot, root, 30.0, times)
    assert acc(linear_rot) > 3 * true_acc                            # slerp jolts on the frames
    assert acc(smooth_rot) < 1.5 * true_acc
    assert np.abs(np.diff(smooth_pos[:, 0], n=2)).max() < 1.5 * 100 * (2 * np.pi) ** 2 / 120.0 ** 2


def test_forward_kinematics_of_some_joints_is_that_of_all():
    """global_transforms(joints=...) computes those joints and their ancestors exactly as the
    whole body's, and leaves the others NaN."""
    from lsopa_cli.body import legs
    from lsopa_cli.formats.bvh import read_bvh
    from lsopa_cli.skeleton import global_transforms
    m = read_bvh("data_samples/walk.bvh")
    ankles = [leg.ankle for leg in legs(m.skeleton)]
    g_rot, g_pos = global_transforms(m.skeleton, m.rotations, m.root_positions)
    s_rot, s_pos = global_transforms(m.skeleton, m.rotations, m.root_positions, ankles)
    chain = set()
    for j in ankles:
        while j >= 0:
            chain.add(j)
            j = m.skeleton.parents[j]
    assert 0 < len(chain) < m.skeleton.n_joints
    for j in range(m.skeleton.n_joints):
        if j in chain:
            np.testing.assert_array_equal(s_rot[:, j], g_rot[:, j])
            np.testing.assert_array_equal(s_pos[:, j], g_pos[:, j])
        else:
            assert np.isnan(s_rot[:, j]).all() and np.isnan(s_pos[:, j]).all()
