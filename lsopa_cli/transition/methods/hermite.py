"""hermite: velocity-matched cubic Hermite curves, the strongest model-free baseline.

Joint j's rotation is R_A exp(v(s)), v a cubic Hermite curve in the tangent space at R_A (A's
last frame) from 0 to log(R_A^T R_B), whose end tangents are the angular velocities at A's end
and at B's start (measured over `span` frames, per frame) times K+1, because s runs over K+1
frames. The root position likewise with finite-difference velocities. Never looks into the gap.
At B's end the body-frame angular velocity is used in the tangent space at R_A: exact at A's
end, an approximation at B's that is close for the short gaps this is meant for.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..gap import Gap, carried, smoothstep
from ..rotations import exp, log, rel
from .base import PoseMethod
from .slerp import fractions


def cubic(s: np.ndarray, p0: ArrayLike, p1: ArrayLike, m0: ArrayLike, m1: ArrayLike) -> np.ndarray:
    """The cubic Hermite curve at s [K] from p0 to p1 with end tangents m0, m1 (any shape)."""
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    shape = (-1,) + (1,) * np.ndim(p0)
    return (h00.reshape(shape) * p0 + h10.reshape(shape) * m0 + h01.reshape(shape) * p1
            + h11.reshape(shape) * m1)


def hermite(a_rots: np.ndarray, a_roots: np.ndarray, b_rots: np.ndarray, b_roots: np.ndarray, k: int,
            span: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """a_rots [>= span+1, J, 3, 3] (A up to its last frame), b_rots [>= span+1, J, 3, 3] (B from
    its first), roots [., 3] likewise -> rotations [K, J, 3, 3], root positions [K, 3]."""
    s = fractions(k)
    r_a = a_rots[-1]
    end = log(rel(r_a, b_rots[0]))                                 # [J, 3]
    w_a = log(rel(a_rots[-1 - span], a_rots[-1])) / span
    w_b = log(rel(b_rots[0], b_rots[span])) / span
    v = cubic(s, np.zeros_like(end), end, w_a * (k + 1), w_b * (k + 1))
    rots = r_a[None] @ exp(v)
    roots = cubic(s, a_roots[-1], b_roots[0], (a_roots[-1] - a_roots[-1 - span]) / span * (k + 1),
                  (b_roots[span] - b_roots[0]) / span * (k + 1))
    return rots, roots


def fill(gap: Gap) -> tuple[np.ndarray, np.ndarray]:
    return hermite(gap.a_rotations[-2:], gap.a_root[-2:], gap.b_rotations[:2], gap.b_root[:2], gap.n_frames)


METHOD = PoseMethod("hermite", "velocity-matched cubic Hermite (no model)", fill)


def faded(a_rots: np.ndarray, a_roots: np.ndarray, b_rots: np.ndarray, b_roots: np.ndarray, k: int,
          fps: float, span: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Like hermite, but for a long gap: each end's velocity fades as the blend's root rule fades
    the root's (transition.gap.carry) instead of being carried across the whole gap, so the
    joints do not swing through a pose in neither clip (a cubic's excursion grows with the gap's
    length times the end speed) and the pose comes to rest as the root does.

    With H the smoothstep over the gap's time T, C = transition.gap.carried (the integral of the
    carry profile), f_A(t) = v_A C(t) and f_B(t) = -v_B C(T - t):
        p(t) = p_A + (p_B - p_A) H + (1 - H) f_A + H f_B.
    It starts on p_A with velocity v_A and ends on p_B with velocity v_B (H' = 0 at both ends,
    f_A(0) = f_B(T) = 0, C' = 1 at 0), and in a long gap strays at most |v| CARRY_FADE_S from
    the smoothstep between them."""
    s = fractions(k)
    t, T = s * (k + 1) / fps, (k + 1) / fps
    h = smoothstep(s)

    def curve(p0, p1, v0, v1):       # v per second
        shape = (-1,) + (1,) * np.ndim(p0)
        h_, fa_, fb_ = (x.reshape(shape) for x in (h, carried(t, T), -carried(T - t, T)))
        return p0 + (p1 - p0) * h_ + (1 - h_) * fa_ * v0 + h_ * fb_ * v1

    r_a = a_rots[-1]
    end = log(rel(r_a, b_rots[0]))
    w_a = log(rel(a_rots[-1 - span], a_rots[-1])) / span * fps
    w_b = log(rel(b_rots[0], b_rots[span])) / span * fps
    rots = r_a[None] @ exp(curve(np.zeros_like(end), end, w_a, w_b))
    roots = curve(a_roots[-1], b_roots[0], (a_roots[-1] - a_roots[-1 - span]) / span * fps,
                  (b_roots[span] - b_roots[0]) / span * fps)
    return rots, roots
