"""What the two inertial methods share: each clip end's velocity and the clip extrapolated from
that end along it (rotations in the body-frame tangent space, R(d) = R_end exp(d w))."""

from __future__ import annotations

import numpy as np

from ..rotations import exp, log, rel

SPAN = 2      # frames over which an end velocity is measured (as continuation's Hermite uses)


def end_rates(gap, span: int = SPAN):
    """(w_a [J, 3] rad/s, v_a [3] units/s) at A's last frame and (w_b, v_b) at B's first: the
    body-frame angular velocity of every joint and the root's velocity, over `span` frames (or
    fewer where a clip is shorter)."""
    fps = gap.fps
    sa = max(1, min(span, len(gap.a_root) - 1))
    sb = max(1, min(span, len(gap.b_root) - 1))
    if len(gap.a_root) < 2:
        w_a, v_a = np.zeros(gap.a_rotations.shape[1:-1]), np.zeros(3)
    else:
        w_a = log(rel(gap.a_rotations[-1 - sa], gap.a_rotations[-1])) / sa * fps
        v_a = (gap.a_root[-1] - gap.a_root[-1 - sa]) / sa * fps
    if len(gap.b_root) < 2:
        w_b, v_b = np.zeros(gap.b_rotations.shape[1:-1]), np.zeros(3)
    else:
        w_b = log(rel(gap.b_rotations[0], gap.b_rotations[sb])) / sb * fps
        v_b = (gap.b_root[sb] - gap.b_root[0]) / sb * fps
    return (w_a, v_a), (w_b, v_b)


def extrapolated(rot, root, w, v, d):
    """One pose (rot [J, 3, 3], root [3]) moved on by d [K] seconds' worth of its velocity (w [J, 3],
    v [3]; d < 0 goes back in time): rotations [K, J, 3, 3], root [K, 3]."""
    d = np.asarray(d, dtype=float)
    return rot[None] @ exp(d[:, None, None] * w[None]), root[None] + d[:, None] * v[None]


def times(k: int, fps: float):
    """(t [K], T): the K frames' times after A's last frame, and the time of B's first frame."""
    return np.arange(1, k + 1) / fps, (k + 1) / fps


def decayed(t, half_life_s: float):
    """D(t) = (1 - exp(-lam t)) / lam, lam = ln 2 / half_life_s: seconds of motion at the initial
    velocity carried by a velocity that halves every half_life_s."""
    lam = np.log(2.0) / half_life_s
    return (1.0 - np.exp(-lam * np.asarray(t, dtype=float))) / lam


def unwrap_towards(v, ref):
    """Rotation vectors v [..., 3] turned into the equivalent ones (angle + 2 pi n about the same
    axis) nearest ref [..., 3]: the log of two nearby rotations near a half turn can flip to the
    other side, and their difference is then no velocity."""
    angle = np.linalg.norm(v, axis=-1, keepdims=True)
    axis = np.where(angle > 1e-12, v / np.where(angle > 1e-12, angle, 1.0), 0.0)
    best = v.copy()
    for n in (-1, 1):
        cand = axis * (angle + 2 * np.pi * n)
        closer = np.linalg.norm(cand - ref, axis=-1, keepdims=True) < np.linalg.norm(best - ref, axis=-1, keepdims=True)
        best = np.where(closer, cand, best)
    return best
