"""inertialization: switch to B at once and let the offset from A die out (Bollo, GDC 2018).

A game switches to the target animation and adds to it an offset, the difference between the
source's last pose and the target's, that a quintic brings to zero with zero velocity and
acceleration. Here the target must be B before its first frame, which does not exist, so the
construction over a gap of K frames (t from 0 at A's last frame to T = (K+1)/fps at B's first):

1. The target: B's first pose run backward along B's entry velocity, that velocity halving
   every RUN_BACK_HALF_LIFE_S seconds further back: target(t) = B_0 moved by -D(T - t) of
   (w_B, v_B), D(s) = (1 - exp(-lam s)) / lam (ends.decayed). At t = T it is B_0 with velocity
   (w_B, v_B); further back it stays near B_0 (at most RUN_BACK_HALF_LIFE_S / ln 2 seconds of
   B's entry motion away), so the offset stays what A's end and B's start differ by. (Run back
   at a constant velocity over a 1 s gap, an arm swinging at 5 rad/s would aim at a pose 290
   degrees away: a first version did, and 1 s gaps of the CMU gap suite came out up to 35 cm
   off (02_06, 05_02 mid-take), against 11-15 cm with this run-back and the unwrapping below.)
2. The offset o(t) = target(t)^-1 A(t) (tangent space, per joint: log of the relative rotation,
   the earlier one unwrapped toward the later; root: the difference), known at A's last frame
   and `SPAN` frames before: o_0 and its velocity o'_0 by the finite difference.
3. q(t), the quintic with q(0) = o_0, q'(0) = o'_0, q''(0) = 0 and q = q' = q'' = 0 at t1, the
   decay time (solve.inertialization_s, at most T, the whole gap when null); q = 0 after t1.
4. The frame: target(t) exp(q(t)) (root: target + q).

So the first frame leaves A with A's velocity (q'(0) = o'_0 adds back what the target's velocity
lacks), the transition reaches B_0 exactly with B's entry velocity (q and q' vanish), and there
is no jump. q''(0) = 0 rather than A's acceleration: a second difference of captured motion at
120 fps is mostly noise, and a quintic fed with it swings. Unlike Bollo, t1 is not shortened to
avoid overshoot: the gap's length is fixed and the offset must be gone by B's first frame.
"""

from __future__ import annotations

import numpy as np

from ..rotations import exp, log, rel
from .base import PoseMethod
from .ends import SPAN, decayed, end_rates, extrapolated, times, unwrap_towards

DECAY_S = None    # solve.inertialization_s's default: the offset decays over the whole gap
# How far back B's entry velocity is followed for the target: as dead blending carries A on
# (solve.dead_blending_half_life_s's default, which says why), so the two methods differ in how
# they blend, not in how far they trust an end's velocity.
RUN_BACK_HALF_LIFE_S = 0.1


def quintic(t, t1: float, x0, v0):
    """The quintic at times t [K] (clipped to [0, t1]) from x0 with velocity v0 (per second) and zero
    acceleration to 0 with zero velocity and acceleration at t1; x0, v0 of any shape."""
    u = np.clip(np.asarray(t, dtype=float) / t1, 0.0, 1.0).reshape((-1,) + (1,) * np.ndim(x0))
    x0, big_v = np.asarray(x0, float), np.asarray(v0, float) * t1
    c3, c4, c5 = -(6 * big_v + 10 * x0), 8 * big_v + 15 * x0, -(3 * big_v + 6 * x0)
    return x0 + big_v * u + c3 * u**3 + c4 * u**4 + c5 * u**5


def inertialize(gap, decay_s: float | None = DECAY_S):
    k, fps = gap.n_frames, gap.fps
    t, T = times(k, fps)
    t1 = T if decay_s is None else min(float(decay_s), T)
    (_, _), (w_b, v_b) = end_rates(gap)
    b0_rot, b0_root = gap.b_rotations[0], gap.b_root[0]

    def target(at):
        return extrapolated(b0_rot, b0_root, w_b, v_b, -decayed(T - np.asarray(at, float), RUN_BACK_HALF_LIFE_S))

    # The offset at A's last frame and SPAN frames before it.
    s = max(1, min(SPAN, len(gap.a_root) - 1))
    tr, tp = target([-s / fps, 0.0])
    a_rot, a_root = gap.a_rotations[[-1 - s, -1]], gap.a_root[[-1 - s, -1]]
    o_rot, o_root = log(rel(tr, a_rot)), a_root - tp
    o_rot[0] = unwrap_towards(o_rot[0], o_rot[1])
    q_rot = quintic(t, t1, o_rot[1], (o_rot[1] - o_rot[0]) * fps / s)
    q_root = quintic(t, t1, o_root[1], (o_root[1] - o_root[0]) * fps / s)
    rots, roots = target(t)
    return rots @ exp(q_rot), roots + q_root


def fill(gap):
    settings = gap.settings or {}
    return inertialize(gap, settings.get("inertialization_s", DECAY_S))


METHOD = PoseMethod("inertialization", "switch to B, the offset from A decayed by a quintic (no model)", fill)
