"""lsopa_cli.rotation against scipy's Rotation, to the last bit: random rotations and the edge
cases (identity, half turns, gimbal locks, near-zero and near-pi angles, non-orthogonal
matrices, quaternions with w < 0 and w = 0), then round trips that hold whatever scipy does."""

import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from lsopa_cli import rotation as rot

SEQS = ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX",
        "xyx", "xzx", "yxy", "yzy", "zxz", "zyz", "XYX", "ZXZ", "YZY"]


def _quats(seed=0, n=4000):
    """Random unit quaternions (half of them with w < 0) and the special ones."""
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    special = [[0, 0, 0, 1], [0, 0, 0, -1], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [-1, 0, 0, 0],
               [0, -1, 0, 0], [0, 0, -1, 0], [0.5, 0.5, 0.5, 0.5], [np.sqrt(0.5), 0, 0, np.sqrt(0.5)],
               [0, np.sqrt(0.5), 0, -np.sqrt(0.5)], [1e-9, 0, 0, 1], [0, 3e-4, 0, 1], [1, 1e-9, 0, 0],
               [0, 0, 1, 1e-9], [np.sqrt(0.5), 0, np.sqrt(0.5), 0]]
    special = np.array(special, float)
    special /= np.linalg.norm(special, axis=1, keepdims=True)
    # as scipy holds them: from_quat normalises once more (not a no-op to the last bit)
    return Rotation.from_quat(np.concatenate([q, special])).as_quat()


def _held(q):
    """scipy's Rotation holding the quaternions q as they are."""
    return Rotation(q, normalize=False)


def _gimbal(seq, n=50, seed=1):
    """Rotations at a gimbal lock of `seq` (middle angle at its ends) and within 1e-7 of it."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-np.pi, np.pi, size=(n, 3))
    lo, hi = (0.0, np.pi) if seq[0].lower() == seq[2].lower() else (-np.pi / 2, np.pi / 2)
    a[:, 1] = rng.choice([lo, hi, lo + 5e-8, hi - 5e-8, lo + 2e-7, hi - 2e-7], size=n)
    return a


def test_matrix_and_quaternion_conversions_match_scipy_exactly():
    q = _quats()
    np.testing.assert_array_equal(rot.normalise(2.5 * q), Rotation.from_quat(2.5 * q).as_quat())
    m = Rotation.from_quat(q).as_matrix()
    np.testing.assert_array_equal(rot.as_matrix(rot.normalise(q)), m)
    np.testing.assert_array_equal(rot.as_matrix(q), _held(q).as_matrix())
    np.testing.assert_array_equal(rot.from_matrix(m), Rotation.from_matrix(m).as_quat())
    # each of the four branches of the matrix -> quaternion formula is taken
    trace = np.trace(m, axis1=1, axis2=2)
    choice = np.argmax(np.stack([m[:, 0, 0], m[:, 1, 1], m[:, 2, 2], trace], 1), 1)
    assert set(choice) == {0, 1, 2, 3}
    # stacks of any leading shape, and one matrix alone
    np.testing.assert_array_equal(rot.from_matrix(m[:40].reshape(5, 8, 3, 3)).reshape(40, 4),
                                  Rotation.from_matrix(m[:40]).as_quat())
    np.testing.assert_array_equal(rot.from_matrix(m[7]), Rotation.from_matrix(m[7]).as_quat())


def test_non_orthogonal_matrices_are_orthogonalised_as_scipy_does():
    rng = np.random.default_rng(2)
    m = Rotation.from_quat(_quats(3, 200)).as_matrix() + rng.normal(scale=1e-6, size=(216, 3, 3))
    m[::3] += rng.normal(scale=1e-14, size=m[::3].shape)    # within the tolerance: kept as is
    np.testing.assert_array_equal(rot.from_matrix(m), Rotation.from_matrix(m).as_quat())
    with pytest.raises(ValueError):
        rot.from_matrix(np.diag([1.0, 1.0, -1.0]))


def test_rotation_vectors_match_scipy_exactly():
    q = _quats()
    np.testing.assert_array_equal(rot.as_rotvec(q), _held(q).as_rotvec())
    rng = np.random.default_rng(4)
    axis = rng.normal(size=(3000, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    # angles across the small-angle series' edge (1e-3), zero, and up to and around pi
    angle = np.concatenate([rng.uniform(0, 4, 2000), rng.uniform(0, 2e-3, 600), np.zeros(100),
                            np.pi + rng.uniform(-1e-9, 1e-9, 200), np.full(100, 1e-3)])
    v = axis * angle[:, None]
    np.testing.assert_array_equal(rot.from_rotvec(v), Rotation.from_rotvec(v).as_quat())
    np.testing.assert_array_equal(rot.matrix_from_rotvec(v), Rotation.from_rotvec(v).as_matrix())
    m = Rotation.from_rotvec(v).as_matrix()
    np.testing.assert_array_equal(rot.rotvec_from_matrix(m), Rotation.from_matrix(m).as_rotvec())
    np.testing.assert_array_equal(rot.from_rotvec(v[5]), Rotation.from_rotvec(v[5]).as_quat())


@pytest.mark.parametrize("seq", SEQS)
def test_euler_angles_match_scipy_exactly(seq):
    rng = np.random.default_rng(5)
    angles = np.concatenate([rng.uniform(-200, 200, size=(1500, 3)), np.degrees(_gimbal(seq)),
                             np.zeros((1, 3)), np.full((1, 3), 180.0), np.full((1, 3), 90.0)])
    np.testing.assert_array_equal(rot.from_euler(seq, angles, degrees=True),
                                  Rotation.from_euler(seq, angles, degrees=True).as_quat())
    q = np.concatenate([_quats(6, 1500), Rotation.from_euler(seq, _gimbal(seq)).as_quat()])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)     # scipy's gimbal-lock warning
        for degrees in (False, True):
            np.testing.assert_array_equal(rot.as_euler(q, seq, degrees=degrees),
                                          _held(q).as_euler(seq, degrees=degrees))
        m = _held(q).as_matrix()
        np.testing.assert_array_equal(rot.euler_from_matrix(m, seq, degrees=True),
                                      Rotation.from_matrix(m).as_euler(seq, degrees=True))


@pytest.mark.parametrize("seq", ["x", "Y", "z", "xy", "ZX", "yz", "XY"])
def test_euler_with_fewer_axes_matches_scipy_exactly(seq):
    rng = np.random.default_rng(7)
    angles = rng.uniform(-190, 190, size=(300, len(seq)))
    np.testing.assert_array_equal(rot.matrix_from_euler(seq, angles, degrees=True),
                                  Rotation.from_euler(seq, angles, degrees=True).as_matrix())
    if len(seq) == 1:
        np.testing.assert_array_equal(rot.matrix_from_euler(seq, 30.0, degrees=True),
                                      Rotation.from_euler(seq, 30.0, degrees=True).as_matrix())
    np.testing.assert_array_equal(rot.matrix_from_euler("zyx", [10.0, 20.0, 30.0], degrees=True),
                                  Rotation.from_euler("zyx", [10.0, 20.0, 30.0], degrees=True).as_matrix())


def test_products_inverses_means_and_slerp_match_scipy_exactly():
    p, q = _quats(8, 1000), _quats(9, 1000)
    rp, rq = _held(p), _held(q)
    np.testing.assert_array_equal(rot.multiply(p, q), (rp * rq).as_quat())
    np.testing.assert_array_equal(rot.multiply(p[3], q), (rp[3] * rq).as_quat())
    np.testing.assert_array_equal(rot.inverse(p), rp.inv().as_quat())
    np.testing.assert_array_equal(rot.as_rotvec(rot.multiply(rot.inverse(p), q)), (rp.inv() * rq).as_rotvec())
    m = rp.as_matrix()
    near = Rotation.from_rotvec(np.random.default_rng(10).normal(scale=0.3, size=(500, 3))).as_matrix()
    for stack in (m, near):
        np.testing.assert_array_equal(rot.mean_matrix(stack), Rotation.from_matrix(stack).mean().as_matrix())
    times = np.cumsum(np.random.default_rng(11).uniform(0.1, 1.0, 40))
    at = np.concatenate([times, np.linspace(times[0], times[-1], 333)])
    np.testing.assert_array_equal(rot.slerp_matrices(times, near[:40], at),
                                  Slerp(times, Rotation.from_matrix(near[:40]))(at).as_matrix())
    w = np.linspace(0, 1, 17)
    np.testing.assert_array_equal(rot.slerp_matrices([0.0, 1.0], m[:2], w),
                                  Slerp([0.0, 1.0], Rotation.from_matrix(m[:2]))(w).as_matrix())
    with pytest.raises(ValueError):
        rot.slerp([0.0, 1.0], p[:2], [1.5])


def test_round_trips():
    """Properties of the maths, independent of scipy: each conversion undone by its inverse."""
    q = _quats(12, 2000)
    m = rot.as_matrix(q)
    np.testing.assert_allclose(m @ np.transpose(m, (0, 2, 1)), np.broadcast_to(np.eye(3), m.shape), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(m), 1.0, atol=1e-14)
    back = rot.from_matrix(m)
    np.testing.assert_allclose(np.abs(np.sum(back * q, axis=1)), 1.0, atol=1e-14)   # q or -q
    v = rot.as_rotvec(q)
    assert np.all(np.linalg.norm(v, axis=1) <= np.pi + 1e-12)
    np.testing.assert_allclose(rot.matrix_from_rotvec(v), m, atol=1e-14)
    for seq in ("xyz", "ZXY", "zxz"):
        np.testing.assert_allclose(rot.matrix_from_euler(seq, rot.as_euler(q, seq)), m, atol=1e-12)
    # the product is composition of matrices; the inverse is the transpose
    p = _quats(13, 2000)
    np.testing.assert_allclose(rot.as_matrix(rot.multiply(p, q)), rot.as_matrix(p) @ m, atol=1e-14)
    np.testing.assert_allclose(rot.as_matrix(rot.inverse(q)), np.transpose(m, (0, 2, 1)), atol=1e-15)
    # identity, a half turn about y, a quarter turn about z
    np.testing.assert_array_equal(rot.as_matrix([0.0, 0.0, 0.0, 1.0]), np.eye(3))
    np.testing.assert_allclose(rot.matrix_from_rotvec([0.0, np.pi, 0.0]), np.diag([-1.0, 1.0, -1.0]), atol=1e-15)
    np.testing.assert_allclose(rot.matrix_from_euler("z", 90.0, degrees=True),
                               [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    # slerp half way between identity and a turn is the half turn
    half = rot.slerp([0.0, 1.0], [[0, 0, 0, 1.0], rot.from_rotvec([0.0, 0.0, 1.2])], [0.5])
    np.testing.assert_allclose(rot.as_rotvec(half), [[0.0, 0.0, 0.6]], atol=1e-15)
