"""Rotation-matrix helpers shared by the pose-space methods: log, exp, relative rotation."""

from __future__ import annotations

import numpy as np

from .. import rotation


# Rotation vectors [..., 3] of rotation matrices [..., 3, 3], and back (any leading shape).
log = rotation.rotvec_from_matrix
exp = rotation.matrix_from_rotvec


def rel(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a^T b for stacks of rotation matrices."""
    return np.swapaxes(a, -1, -2) @ b


def slerp_towards(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Per-frame slerp from a to b [K, J, 3, 3] by weights w [K]."""
    return a @ exp(log(rel(a, b)) * w[:, None, None])
