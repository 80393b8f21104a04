"""Keep the transition's joint rotations within the range the clips use next to it.

A made pose can bend a joint further than either clip does there (a GP falling back to its mean,
an extrapolating curve). Each joint's local rotations in A's last and B's first frames give a
box in rotation-vector coordinates about their mean rotation; a transition frame's rotation is
clipped into that box widened by ``FinishingParams.limits_margin_deg``. Clipping is continuous, so no frame jumps, once
the frames' rotation vectors are made continuous too (``unwrap_rotvecs``: a rotation half a turn
from the mean has two rotation vectors, and the plain one flips side between two frames). The
root joint is left alone: its turning is the root rule's.
"""

from __future__ import annotations

import numpy as np

from .. import rotation
from .params import DEFAULT


def mean_rotation(rotations: np.ndarray) -> np.ndarray:
    """The chordal mean [3, 3] of rotation matrices [M, 3, 3]: the rotation nearest their sum."""
    u, _, vt = np.linalg.svd(rotations.sum(axis=0))
    d = np.sign(np.linalg.det(u @ vt))
    return u @ np.diag([1.0, 1.0, d]) @ vt


def unwrap_rotvecs(v: np.ndarray) -> np.ndarray:
    """Rotation vectors [F, 3] of the same rotations, continuous from frame to frame: each one is
    the vector of its rotation (v, or v -/+ 2 pi v/|v|) nearest the previous frame's. Rotations
    crossing half a turn from the reference otherwise flip from about +pi n to -pi n."""
    out = np.array(v, dtype=float)
    for t in range(1, len(out)):
        n = np.linalg.norm(out[t])
        if n < 1e-12:
            continue
        axis = out[t] / n
        options = out[t][None] + np.outer([0.0, -2.0 * np.pi, 2.0 * np.pi], axis)
        out[t] = options[np.argmin(np.linalg.norm(options - out[t - 1], axis=1))]
    return out


def clamp_to_clips(rotations: np.ndarray, t0: int, t1: int, fps: float,
                   margin_deg: float = DEFAULT.limits_margin_deg,
                   window_s: float = DEFAULT.context_s) -> np.ndarray:
    """Local rotations [F, J, 3, 3] of a span with the transition frames [t0, t1) clipped, joint
    by joint (the root aside), into the range of A's frames [t0 - w, t0) and B's [t1, t1 + w)
    (w = `window_s` of frames) plus `margin_deg`. Frames outside the transition are returned
    unchanged, as are rotations already within range."""
    out = np.array(rotations, dtype=float)
    if t1 <= t0:
        return out
    w = max(1, int(round(window_s * fps)))
    clips = np.concatenate([out[max(0, t0 - w): t0], out[t1: t1 + w]])
    if len(clips) == 0:
        return out
    margin = np.radians(margin_deg)
    for j in range(1, out.shape[1]):
        mean = mean_rotation(clips[:, j])
        seen = rotation.rotvec_from_matrix(mean.T @ clips[:, j])
        lo, hi = seen.min(axis=0) - margin, seen.max(axis=0) + margin
        made = unwrap_rotvecs(rotation.rotvec_from_matrix(mean.T @ out[t0:t1, j]))
        clipped = np.clip(made, lo, hi)
        moved = np.any(clipped != made, axis=1)
        if moved.any():
            out[t0:t1][moved, j] = mean @ rotation.matrix_from_rotvec(clipped[moved])
    return out
