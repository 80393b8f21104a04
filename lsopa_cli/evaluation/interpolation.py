"""Model-free in-betweening baselines on local joint rotations and the root position.

Both fill the K frames strictly between A's last frame and B's first, at s_k = k/(K+1):

* slerp:   every joint's local rotation slerped from A's last to B's first, the root position
           interpolated linearly (the LaFAN1 "interpolation" baseline).
* hermite: velocity-matched cubic Hermite curves. Joint j's rotation is R_A exp(v(s)) with v a
           cubic Hermite curve in the tangent space at R_A from 0 to log(R_A^T R_B), whose end
           tangents are the one-frame angular velocities at A's end (A's last two frames) and at
           B's start (B's first two), times K+1 (they are per frame, s runs over K+1 frames).
           The root position likewise with finite-difference velocities. Never looks into the gap.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation


def _s(k: int) -> np.ndarray:
    return np.arange(1, k + 1) / (k + 1)


def _log(r: np.ndarray) -> np.ndarray:
    return Rotation.from_matrix(r.reshape(-1, 3, 3)).as_rotvec().reshape(r.shape[:-2] + (3,))


def _exp(v: np.ndarray) -> np.ndarray:
    return Rotation.from_rotvec(v.reshape(-1, 3)).as_matrix().reshape(v.shape[:-1] + (3, 3))


def _rel(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a^T b for stacks of rotation matrices."""
    return np.swapaxes(a, -1, -2) @ b


def slerp(a_rot, a_root, b_rot, b_root, k: int):
    """Rotations [K, J, 3, 3] and root positions [K, 3]. a_rot/b_rot are single frames [J, 3, 3]."""
    s = _s(k)
    v = _log(_rel(a_rot, b_rot))                                   # [J, 3]
    rots = a_rot[None] @ _exp(s[:, None, None] * v[None])
    roots = (1 - s)[:, None] * a_root + s[:, None] * b_root
    return rots, roots


def _hermite(s, p0, p1, m0, m1):
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    shape = (-1,) + (1,) * np.ndim(p0)
    return (h00.reshape(shape) * p0 + h10.reshape(shape) * m0 + h01.reshape(shape) * p1
            + h11.reshape(shape) * m1)


def hermite(a_rots, a_roots, b_rots, b_roots, k: int):
    """a_rots [2, J, 3, 3] (A's last two frames), b_rots [2, J, 3, 3] (B's first two), roots
    [2, 3] likewise -> rotations [K, J, 3, 3], root positions [K, 3]."""
    s = _s(k)
    r_a = a_rots[-1]
    end = _log(_rel(r_a, b_rots[0]))                               # [J, 3]
    # One-frame angular velocities in each end's own body frame; at A's end that is exactly the
    # tangent space at R_A. At B's end it is close to it for the short gaps this is meant for.
    w_a = _log(_rel(a_rots[-2], a_rots[-1]))
    w_b = _log(_rel(b_rots[0], b_rots[1]))
    v = _hermite(s, np.zeros_like(end), end, w_a * (k + 1), w_b * (k + 1))
    rots = r_a[None] @ _exp(v)
    roots = _hermite(s, a_roots[-1], b_roots[0], (a_roots[-1] - a_roots[-2]) * (k + 1),
                     (b_roots[1] - b_roots[0]) * (k + 1))
    return rots, roots
