"""dead_blending: A carried on with a dying velocity, cross-faded into B (Holden 2023).

Over a gap of K frames (t from 0 at A's last frame to T = (K+1)/fps at B's first):

* A extrapolated: A's last pose moved on by D(t) = (1 - exp(-lam t)) / lam of its exit velocity
  (every joint's body-frame angular velocity and the root's), lam = ln 2 / h with h the
  half-life solve.dead_blending_half_life_s: the velocity halves every h seconds, so A carries
  on for at most h / ln 2 seconds' worth of its exit motion and then stops where it got to.
* B extrapolated backward the same way from its first pose: moved by -D(T - t) of its entry
  velocity (the blend's B has no frames before its first, which a game's live target has).
* The frame: A's extrapolation slerped (root: lerped) toward B's by smoothstep(t / T).

At t = 0 the weight and its slope are 0: the transition leaves A with A's velocity (D'(0) = 1).
At t = T they are 1 and 0: it arrives on B's first frame with B's velocity.
"""

from __future__ import annotations

from ...motion_ops import smoothstep
from ..rotations import slerp_towards
from .base import PoseMethod
from .ends import decayed, end_rates, extrapolated, times

HALF_LIFE_S = 0.1   # solve.dead_blending_half_life_s's default (configs/default.yaml says why)


def dead_blend(gap, half_life_s: float = HALF_LIFE_S):
    t, T = times(gap.n_frames, gap.fps)
    (w_a, v_a), (w_b, v_b) = end_rates(gap)
    a_rot, a_root = extrapolated(gap.a_rotations[-1], gap.a_root[-1], w_a, v_a, decayed(t, half_life_s))
    b_rot, b_root = extrapolated(gap.b_rotations[0], gap.b_root[0], w_b, v_b, -decayed(T - t, half_life_s))
    w = smoothstep(t / T)
    return slerp_towards(a_rot, b_rot, w), (1 - w)[:, None] * a_root + w[:, None] * b_root


def fill(gap):
    settings = gap.settings or {}
    return dead_blend(gap, float(settings.get("dead_blending_half_life_s", HALF_LIFE_S)))


METHOD = PoseMethod("dead_blending", "A extrapolated with a decaying velocity, smoothstep cross-fade into B (no model)",
                    fill)
