"""Stand the transition on the ground: the root's height follows the legs.

A made pose can be one no clip has at that root height: a stride frozen while the body slows to
a stand keeps A's walking height with both feet off the floor, and the figure floats. Here the
root of every floating transition frame moves down so that its lowest foot point stands at the level
the clips' feet stand on (the median over A's last and B's first second of the lowest foot point,
blended from A's to B's across the transition). The correction is smoothed over ``SMOOTH_S`` (the
lowest point switches feet) and fades in and out over ``RAMP_S`` at the seams, so A's last and B's
first frame are met exactly and nothing jumps. Only heights change; the planar path is the
method's.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import uniform_filter1d

from ..skeleton import Skeleton
from ..motion_ops import smoothstep
from .contacts import legs as find_legs
from .contacts import motion_foot_points_cm

RAMP_S = 0.25      # the correction fades to 0 over this at each seam
SMOOTH_S = 0.2     # moving-average window on the correction
LEVEL_S = 1.0      # how much of each clip gives its feet's level


def ground_root(skeleton: Skeleton, rotations: np.ndarray, root_positions: np.ndarray, fps: float,
                t0: int, t1: int) -> np.ndarray:
    """Root positions [F, 3] (file units) of the span with the transition frames [t0, t1)
    lowered where the lowest foot point floats above the clips' level, onto that level; A's frames [0, t0) and B's
    [t1, F) come back unchanged. A skeleton without legs, or a span with no frames of A or of B,
    comes back unchanged."""
    out = np.array(root_positions, dtype=float)
    leg_list = find_legs(skeleton)
    if not leg_list or t1 <= t0 or t0 < 1 or t1 >= len(out):
        return out
    low = motion_foot_points_cm(skeleton, rotations, out, leg_list)[..., 1].reshape(len(out), -1).min(axis=1)
    n = max(1, int(round(LEVEL_S * fps)))
    level_a, level_b = np.median(low[max(0, t0 - n): t0]), np.median(low[t1: t1 + n])
    s = (np.arange(t0, t1) - (t0 - 1)) / (t1 - t0 + 1)
    miss = (1 - s) * level_a + s * level_b - low[t0:t1]
    # Only down: a floating figure is lowered onto its feet. Raising the root for a foot that
    # dips would pull planted feet out of reach (the foot lock lifts a dipping foot instead).
    miss = np.minimum(0.0, uniform_filter1d(miss, max(1, int(round(SMOOTH_S * fps))), mode="nearest"))
    k = np.arange(t0, t1)
    ramp = smoothstep(np.minimum(k - (t0 - 1), t1 - k) / max(1.0, RAMP_S * fps))
    out[t0:t1, 1] += ramp * miss / skeleton.unit_cm
    return out
