"""The root: standing on the ground and within the clips' heights.

A made pose can be one no clip has at that root height. A stride frozen while the body slows to a
stand keeps A's walking height with both feet off the floor, and the figure floats; a curve that
matches B's entry velocity extrapolates a quick rise backward, and the body dips into a squat
neither clip makes. Two corrections of the root's height, both smoothed over ``root_smooth_s``
and faded in and out over ``root_ramp_s`` at the seams, so A's last and B's first frame are met
exactly and nothing jumps:

* :func:`ground_root`: where the transition's lowest foot point floats above the level the clips'
  feet stand at (each clip's contact level, :func:`lsopa_cli.body.contact_ground`, blended from
  A's to B's across the transition), the root comes down onto it. Only down: a dipping foot is
  lifted by the feet step instead.
* :func:`keep_root_in_range`: where the root goes under the lower of the clips' lowest root
  heights (A's last and B's first ``context_s``), it is raised to it.

Only heights change; the planar path is the method's.
"""

from __future__ import annotations

import numpy as np

from .. import filters
from ..body import contact_ground, legs as find_legs, motion_foot_points_cm
from ..motion_ops import smoothstep
from ..skeleton import Skeleton
from .params import DEFAULT, FinishingParams


def _ramp(t0: int, t1: int, fps: float, params: FinishingParams) -> np.ndarray:
    k = np.arange(t0, t1)
    return smoothstep(np.minimum(k - (t0 - 1), t1 - k) / max(1.0, params.root_ramp_s * fps))


def _smooth(x: np.ndarray, fps: float, params: FinishingParams) -> np.ndarray:
    return filters.uniform_filter1d(x, max(1, int(round(params.root_smooth_s * fps))), mode="nearest")


def ground_root(skeleton: Skeleton, rotations: np.ndarray, root_positions: np.ndarray, fps: float,
                t0: int, t1: int, params: FinishingParams = DEFAULT) -> np.ndarray:
    """Root positions [F, 3] (file units) of the span with the transition frames [t0, t1)
    lowered where the lowest foot point floats above the clips' level, onto that level; A's frames [0, t0) and B's
    [t1, F) come back unchanged. A skeleton without legs, or a span with no frames of A or of B,
    comes back unchanged."""
    out = np.array(root_positions, dtype=float)
    leg_list = find_legs(skeleton)
    if not leg_list or t1 <= t0 or t0 < 1 or t1 >= len(out):
        return out
    pts = motion_foot_points_cm(skeleton, rotations, out, leg_list)
    low = pts[..., 1].reshape(len(out), -1).min(axis=1)
    level_a = contact_ground(pts[:t0], fps, params.contact).level_cm
    level_b = contact_ground(pts[t1:], fps, params.contact).level_cm
    s = (np.arange(t0, t1) - (t0 - 1)) / (t1 - t0 + 1)
    miss = (1 - s) * level_a + s * level_b - low[t0:t1]
    # Only down: raising the root for a foot that dips would pull planted feet out of reach.
    miss = np.minimum(0.0, _smooth(miss, fps, params))
    out[t0:t1, 1] += _ramp(t0, t1, fps, params) * miss / skeleton.unit_cm
    return out


def keep_root_in_range(root_positions: np.ndarray, t0: int, t1: int, fps: float,
                       params: FinishingParams = DEFAULT) -> np.ndarray:
    """Root positions [F, 3] with the transition frames [t0, t1) raised where the root goes under
    the lower of A's and B's lowest root heights in the span; the raise is widened (so the
    smoothing cannot leave part of a dip) and smoothed."""
    out = np.array(root_positions, dtype=float)
    if t1 <= t0 or t0 < 1 or t1 >= len(out):
        return out
    lowest = min(out[:t0, 1].min(), out[t1:, 1].min())
    raise_by = np.maximum(0.0, lowest - out[t0:t1, 1])
    if not raise_by.any():
        return out
    width = max(1, int(round(params.root_smooth_s * fps)))
    raise_by = _smooth(filters.maximum_filter1d(raise_by, width, mode="nearest"), fps, params)
    out[t0:t1, 1] += _ramp(t0, t1, fps, params) * raise_by
    return out
