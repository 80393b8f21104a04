"""Rotations as arrays: unit quaternions, matrices, rotation vectors and Euler angles.

Pure numpy, so that a blend does not import scipy.spatial (about a third of a second of
start-up: it pulls in scipy.sparse, scipy.special and the k-d tree). Every function takes a
stack of any leading shape and works element by element, with the same arithmetic, in the same
order, as scipy's Rotation does for a stack of rotations (the Cython code that scipy 1.17 runs
for a 1-D stack), so a blend's bytes are those scipy gave: tests/test_rotation.py checks each
function against scipy to the last bit on random and special inputs.

Conventions: a quaternion is (x, y, z, w), scalar last; matrices act on column vectors;
lower-case Euler axes ("xyz") are extrinsic (about the fixed axes, the first applied first),
upper-case ("XYZ") intrinsic (about the moving axes).

The arc tangent goes through Python's math.atan2, which calls the C library's, as the compiled
scipy code does: numpy's own (vectorised, on a CPU with AVX-512) differs from it in the last bit
for about one input in ten, and would make the output depend on the machine. numpy's hypot is
the C library's; Python's math.hypot is not (its own algorithm) and is not used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Tolerances:
    """The conversions' thresholds. Each is scipy's, so that the results are scipy's."""

    # An input matrix whose M M^T is off the identity by more than orthogonal_atol +
    # orthogonal_rtol |I| in any entry (np.isclose's test) is first replaced by the nearest
    # rotation (U V^T of its SVD); within it, the quaternion formula's normalisation suffices.
    orthogonal_atol: float = 1e-12
    orthogonal_rtol: float = 1e-5
    # Below this angle (radians) the rotation-vector scale factors take their Taylor series:
    # sin(a/2)/a and a/sin(a/2) lose digits near 0.
    small_angle: float = 1e-3
    # A middle Euler angle within this of 0 or pi (radians) is a gimbal lock: the outer two
    # are then one turn, given wholly to the first.
    gimbal_eps: float = 1e-7


TOL = Tolerances()
_ATAN2 = np.frompyfunc(math.atan2, 2, 1)
_AXIS = {"x": 0, "y": 1, "z": 2}


def _atan2(y, x) -> np.ndarray:
    return np.asarray(_ATAN2(y, x), dtype=float)


def _normalise(q: np.ndarray) -> np.ndarray:
    """q [N, 4] divided by its norm, the norm summed x, y, z, then w."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    norm = np.sqrt((x * x + y * y + z * z) + w * w)
    if np.any(norm == 0):
        raise ValueError("zero-norm quaternion")
    return q / norm[:, None]


def normalise(q) -> np.ndarray:
    """Unit quaternions [..., 4] from quaternions [..., 4] (none zero)."""
    q = np.asarray(q, dtype=float)
    return _normalise(q.reshape(-1, 4)).reshape(q.shape)


def _compose(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The Hamilton product p q of [N, 4] stacks (either may have N = 1), not normalised."""
    px, py, pz, pw = p[:, 0], p[:, 1], p[:, 2], p[:, 3]
    qx, qy, qz, qw = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.stack([pw * qx + qw * px + (py * qz - pz * qy),
                     pw * qy + qw * py + (pz * qx - px * qz),
                     pw * qz + qw * pz + (px * qy - py * qx),
                     pw * qw - px * qx - py * qy - pz * qz], axis=-1)


def multiply(p, q) -> np.ndarray:
    """Unit quaternions [..., 4] of the products p q (q applied first, then p: as matrices
    M(p) M(q)), normalised; p and q broadcast over their leading shapes."""
    p, q = np.broadcast_arrays(np.asarray(p, dtype=float), np.asarray(q, dtype=float))
    shape = p.shape
    return _normalise(_compose(p.reshape(-1, 4), q.reshape(-1, 4))).reshape(shape)


def inverse(q) -> np.ndarray:
    """The inverse rotations' quaternions [..., 4] (x, y, z negated)."""
    out = np.array(q, dtype=float)
    out[..., :3] *= -1.0
    return out


def from_matrix(m) -> np.ndarray:
    """Unit quaternions [..., 4] of rotation matrices [..., 3, 3].

    A matrix with a non-positive determinant raises ValueError; one that is not orthogonal to
    TOL.orthogonal_atol is first replaced by the rotation nearest it. The quaternion is built from
    the largest of the diagonal and the trace (the best-conditioned of the four formulas), then
    normalised."""
    m = np.array(m, dtype=float)
    shape = m.shape[:-2]
    m = m.reshape(-1, 3, 3)
    r = [[m[:, i, j] for j in range(3)] for i in range(3)]
    det = (r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
           + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]))
    if np.any(det <= 0):
        raise ValueError(f"rotation matrix {int(np.flatnonzero(det <= 0)[0])} has a non-positive determinant")
    # M M^T against the identity, entry by entry, as np.isclose tests it
    off = np.zeros(len(m), bool)
    for i in range(3):
        for k in range(i, 3):
            g = r[i][0] * r[k][0] + r[i][1] * r[k][1] + r[i][2] * r[k][2]
            off |= ~(np.abs(g - float(i == k)) <= TOL.orthogonal_atol + TOL.orthogonal_rtol * float(i == k))
    if off.any():
        u, _, vt = np.linalg.svd(m[off])
        m[off] = u @ vt
        r = [[m[:, i, j] for j in range(3)] for i in range(3)]
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = r
    trace = m00 + m11 + m22
    choice = np.argmax(np.stack([m00, m11, m22, trace]), axis=0)
    # One formula per choice: the largest diagonal entry i gives component i, the sums of the
    # symmetric pairs the two others and the difference of the antisymmetric pair w; the trace
    # gives w and the three differences.
    candidates = np.array([
        [1 - trace + 2 * m00, m10 + m01, m20 + m02, m21 - m12],
        [m01 + m10, 1 - trace + 2 * m11, m21 + m12, m02 - m20],
        [m02 + m20, m12 + m21, 1 - trace + 2 * m22, m10 - m01],
        [m21 - m12, m02 - m20, m10 - m01, 1 + trace]])                  # [choice, component, N]
    q = np.take_along_axis(candidates, choice[None, None], axis=0)[0].T
    return _normalise(np.ascontiguousarray(q)).reshape(shape + (4,))


def as_matrix(q) -> np.ndarray:
    """Rotation matrices [..., 3, 3] of unit quaternions [..., 4]."""
    q = np.asarray(q, dtype=float)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    x2, y2, z2, w2 = x * x, y * y, z * z, w * w
    xy, zw, xz, yw, yz, xw = x * y, z * w, x * z, y * w, y * z, x * w
    m = np.stack([x2 - y2 - z2 + w2, 2 * (xy - zw), 2 * (xz + yw),
                  2 * (xy + zw), -x2 + y2 - z2 + w2, 2 * (yz - xw),
                  2 * (xz - yw), 2 * (yz + xw), -x2 - y2 + z2 + w2], axis=-1)
    return m.reshape(q.shape[:-1] + (3, 3))


def from_rotvec(v) -> np.ndarray:
    """Unit quaternions [..., 4] of rotation vectors [..., 3] (axis times angle, radians)."""
    v = np.asarray(v, dtype=float)
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    angle = np.sqrt(x * x + y * y + z * z)
    small = angle <= TOL.small_angle
    a2 = angle * angle
    with np.errstate(invalid="ignore", divide="ignore"):
        # sin(a/2)/a, by its series 1/2 - a^2/48 + a^4/3840 near 0
        scale = np.where(small, 0.5 - a2 / 48 + a2 * a2 / 3840, np.sin(angle / 2) / angle)
    return np.concatenate([scale[..., None] * v, np.cos(angle / 2)[..., None]], axis=-1)


def as_rotvec(q) -> np.ndarray:
    """Rotation vectors [..., 3] (angle in [0, pi]) of unit quaternions [..., 4]."""
    q = np.asarray(q, dtype=float)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    # The quaternion of the two (q, -q) with w > 0 (ties: the first non-zero of x, y, z > 0),
    # so that the angle 2 atan2(|v|, w) lies in [0, pi].
    flip = (w < 0) | ((w == 0) & ((x < 0) | ((x == 0) & ((y < 0) | ((y == 0) & (z < 0))))))
    q = np.where(flip[..., None], -q, q)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    angle = 2 * _atan2(np.sqrt(x * x + y * y + z * z), w)
    small = angle <= TOL.small_angle
    a2 = angle * angle
    with np.errstate(invalid="ignore", divide="ignore"):
        # a/sin(a/2), by its series 2 + a^2/12 + 7 a^4/2880 near 0
        scale = np.where(small, 2 + a2 / 12 + 7 * a2 * a2 / 2880, angle / np.sin(angle / 2))
    return scale[..., None] * q[..., :3]


def _parse_seq(seq: str) -> tuple[list[int], bool]:
    """Axis indices and whether the sequence is intrinsic (upper case)."""
    if not 1 <= len(seq) <= 3 or not (set(seq) <= set("xyz") or set(seq) <= set("XYZ")):
        raise ValueError(f"Euler sequence {seq!r}: 1 to 3 axes, all of xyz (extrinsic) or all of XYZ")
    if any(a == b for a, b in zip(seq, seq[1:])):
        raise ValueError(f"Euler sequence {seq!r}: consecutive axes must differ")
    return [_AXIS[a] for a in seq.lower()], seq.isupper()


def from_euler(seq: str, angles, degrees: bool = False) -> np.ndarray:
    """Unit quaternions [..., 4] of Euler angles [..., len(seq)] (a scalar for one axis) about
    the axes of `seq` (module docstring)."""
    axes, intrinsic = _parse_seq(seq)
    angles = np.asarray(angles, dtype=float)
    if degrees:
        angles = np.deg2rad(angles)
    if len(axes) == 1 and (angles.ndim == 0 or angles.shape[-1] != 1):
        angles = angles[..., None]
    if angles.shape[-1] != len(axes):
        raise ValueError(f"Euler sequence {seq!r} takes {len(axes)} angle(s) per rotation, got shape {angles.shape}")
    shape = angles.shape[:-1]
    angles = angles.reshape(-1, len(axes))
    q = None
    for n, axis in enumerate(axes):
        e = np.zeros((len(angles), 4))
        e[:, 3] = np.cos(angles[:, n] / 2)
        e[:, axis] = np.sin(angles[:, n] / 2)
        q = e if q is None else _compose(q, e) if intrinsic else _compose(e, q)
    return q.reshape(shape + (4,))


def as_euler(q, seq: str, degrees: bool = False) -> np.ndarray:
    """Euler angles [..., 3] about the three axes of `seq` of unit quaternions [..., 4]: the
    first and third in [-pi, pi], the middle one in [-pi/2, pi/2] (Tait-Bryan sequences) or
    [0, pi] (the first axis repeated). At a gimbal lock (the middle angle within TOL.gimbal_eps of
    its ends) the third angle is 0 and the first takes the whole turn.

    The angles come straight from the quaternion: permuted so that the sequence is x-y-z-like,
    the middle angle is twice the angle between two pairs of its components and the outer two
    the sum and difference of their phases."""
    axes, intrinsic = _parse_seq(seq)
    if len(axes) != 3:
        raise ValueError(f"Euler sequence {seq!r}: three axes")
    q = np.asarray(q, dtype=float)
    shape = q.shape[:-1]
    q = q.reshape(-1, 4)
    extrinsic = not intrinsic
    i, j, k = axes if extrinsic else axes[::-1]
    symmetric = i == k
    if symmetric:
        k = 3 - i - j
    sign = (i - j) * (j - k) * (k - i) // 2     # +1 for an even permutation of x, y, z, -1 odd
    if symmetric:
        a, b, c, d = q[:, 3], q[:, i], q[:, j], q[:, k] * sign
    else:
        a = q[:, 3] - q[:, j]
        b = q[:, i] + q[:, k] * sign
        c = q[:, j] + q[:, 3]
        d = q[:, k] * sign - q[:, i]
    first, third = (0, 2) if extrinsic else (2, 0)
    out = np.empty((len(q), 3))
    out[:, 1] = 2 * _atan2(np.hypot(c, d), np.hypot(a, b))
    lock0 = np.abs(out[:, 1]) <= TOL.gimbal_eps
    lock_pi = ~lock0 & (np.abs(out[:, 1] - np.pi) <= TOL.gimbal_eps)
    half_sum = _atan2(b, a)
    half_diff = _atan2(d, c)
    out[:, first] = half_sum - half_diff
    out[:, third] = half_sum + half_diff
    locked = lock0 | lock_pi
    out[locked, 2] = 0
    out[lock0, 0] = 2 * half_sum[lock0]
    out[lock_pi, 0] = 2 * half_diff[lock_pi] * (-1 if extrinsic else 1)
    if not symmetric:
        out[:, third] *= sign
        out[:, 1] -= np.pi / 2
    out = np.where(out < -np.pi, out + 2 * np.pi, np.where(out > np.pi, out - 2 * np.pi, out))
    if degrees:
        out = np.rad2deg(out)
    return out.reshape(shape + (3,))


def mean(q) -> np.ndarray:
    """The unit quaternion [4] of the mean rotation of unit quaternions [N, 4]: the eigenvector
    of the largest eigenvalue of sum q q^T (the rotation whose quaternion is nearest all of
    them up to sign)."""
    q = np.asarray(q, dtype=float).reshape(-1, 4)
    if len(q) == 0:
        raise ValueError("the mean of no rotations")
    # Weights of one times q^T, not q^T itself: the product's memory layout picks the BLAS
    # kernel, and for over 1,000 rotations np.dot(q.T, q) gives other last bits than scipy's.
    _, v = np.linalg.eigh(np.dot(np.ones(len(q)) * q.T, q))
    return v[:, -1]


def slerp(times, q, at) -> np.ndarray:
    """Unit quaternions [M, 4] at times `at` [M] (within [times[0], times[-1]]) on the
    constant-rate path through the rotations q [N >= 2, 4] at increasing `times` [N]: between
    two keys, the first key turned by the fraction of the way of the relative rotation."""
    times = np.asarray(times, dtype=float)
    q = np.asarray(q, dtype=float)
    at = np.atleast_1d(np.asarray(at, dtype=float))
    if times.ndim != 1 or len(times) != len(q) or len(q) < 2:
        raise ValueError("slerp: at least 2 rotations, one time each")
    step = np.diff(times)
    if np.any(step <= 0):
        raise ValueError("slerp: times must increase")
    turn = as_rotvec(multiply(inverse(q[:-1]), q[1:]))
    ind = np.searchsorted(times, at) - 1
    ind[at == times[0]] = 0
    if np.any((ind < 0) | (ind > len(q) - 2)):
        raise ValueError(f"slerp: times must lie in [{times[0]}, {times[-1]}]")
    alpha = (at - times[ind]) / step[ind]
    return multiply(q[:-1][ind], from_rotvec(turn[ind] * alpha[:, None]))


# Matrix conveniences: the conversions above composed, for callers that keep matrices.

def matrix_from_rotvec(v) -> np.ndarray:
    """Rotation matrices [..., 3, 3] of rotation vectors [..., 3]."""
    return as_matrix(from_rotvec(v))


def rotvec_from_matrix(m) -> np.ndarray:
    """Rotation vectors [..., 3] of rotation matrices [..., 3, 3]."""
    return as_rotvec(from_matrix(m))


def matrix_from_euler(seq: str, angles, degrees: bool = False) -> np.ndarray:
    """Rotation matrices [..., 3, 3] of Euler angles (from_euler)."""
    return as_matrix(from_euler(seq, angles, degrees))


def euler_from_matrix(m, seq: str, degrees: bool = False) -> np.ndarray:
    """Euler angles [..., 3] (as_euler) of rotation matrices [..., 3, 3]."""
    return as_euler(from_matrix(m), seq, degrees)


def mean_matrix(m) -> np.ndarray:
    """The mean rotation [3, 3] (mean) of rotation matrices [N, 3, 3]."""
    return as_matrix(mean(from_matrix(m)))


def slerp_matrices(times, m, at) -> np.ndarray:
    """Rotation matrices [M, 3, 3] at times `at` on the slerp through matrices m [N, 3, 3]."""
    return as_matrix(slerp(times, from_matrix(m), at))
