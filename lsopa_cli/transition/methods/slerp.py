"""slerp: every joint's local rotation slerped from A's last frame to B's first, the root
position interpolated linearly (the LaFAN1 "interpolation" baseline). Needs no model."""

from __future__ import annotations

import numpy as np

from ..rotations import exp, log, rel
from ..gap import Gap
from .base import PoseMethod


def fractions(k: int) -> np.ndarray:
    """s_k = k/(K+1), k = 1..K: the K frames strictly between A's last (s = 0) and B's first (s = 1)."""
    return np.arange(1, k + 1) / (k + 1)


def slerp(a_rot: np.ndarray, a_root: np.ndarray, b_rot: np.ndarray, b_root: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Rotations [K, J, 3, 3] and root positions [K, 3]; a_rot/b_rot are single frames [J, 3, 3]."""
    s = fractions(k)
    v = log(rel(a_rot, b_rot))                                     # [J, 3]
    rots = a_rot[None] @ exp(s[:, None, None] * v[None])
    roots = (1 - s)[:, None] * a_root + s[:, None] * b_root
    return rots, roots


def fill(gap: Gap) -> tuple[np.ndarray, np.ndarray]:
    return slerp(gap.a_rotations[-1], gap.a_root[-1], gap.b_rotations[0], gap.b_root[0], gap.n_frames)


METHOD = PoseMethod("slerp", "joint rotations slerped, root linear (no model)", fill)
