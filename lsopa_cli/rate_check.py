"""A frame rate twice too high, caught from the motion: a step's swing is too quick for a leg.

A foot that leaves the ground and lands somewhere else (a step) swings like a pendulum of leg
length, and a human leg takes about a third of a second or more for it whatever the activity: on
the real takes of the test data at their true rates (the 25 with six steps or more) the upper
quartile of the swings' durations is 0.35-0.80 s (Indian dance stamping the quickest at 0.35 and
0.37; walks, climbing, exercise, modern dance and salsa 0.45-0.80). Read at twice its true rate every swing
lasts half as long: both salsa takes recorded at 60 fps and read at 120 show 0.23-0.24 s. A speed threshold cannot tell: a 2x-fast gentle dance moves no
faster than a real kick. Takes with too few steps (standing, reaching, kicking on the spot) get no
verdict.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .filters import gaussian_filter1d


@dataclass(frozen=True)
class SwingParams:
    """Constants of :func:`swing_time_s`, each with the reason for its value."""

    # Foot positions are smoothed over this many seconds (Gaussian sigma) before speeds are
    # taken: the capture's frame-to-frame jitter would split a swing in two.
    smooth_s: float = 0.02
    # A foot is moving while its speed is over this fraction of its own 95th-percentile speed: a
    # ratio, so the threshold does not depend on the frame rate being right.
    moving_fraction: float = 0.25
    # A swing must lift the foot (cm above the lower of its two ends) and carry it somewhere
    # (cm on the ground): shuffles, pivots and sliding are not steps.
    min_lift_cm: float = 3.0
    min_travel_cm: float = 10.0
    # Fewer steps than this and the take gets no verdict (a quartile of a few is noise).
    min_swings: int = 6
    # The take's swing time is this percentile of its swings' durations: the upper quartile, as
    # quick stamps and shuffles that pass the lift and travel tests pull the median down (Indian
    # dance's first 10 s: median 0.25 s, upper quartile 0.30).
    quantile: float = 75.0
    # A swing time under this many seconds: the rate is probably twice too high. Chosen on the
    # older takes: 60_12.bvh read at 120 fps 0.24 s, the quickest real take at its true rate
    # 94_04 (Indian dance) 0.37 s, 0.29 about their geometric middle. Checked on the validation
    # takes: salsa_10 read at 120 0.23 s, indian_07 0.35 s (0.30 over its first 10 s).
    short_swing_s: float = 0.29


SWING = SwingParams()


def swing_time_s(feet_cm: np.ndarray, fps: float, params: SwingParams = SWING) -> tuple[float, int]:
    """(the swings' duration in seconds at `fps`, at `params.quantile`, and how many swings there
    are) of foot positions
    [F, n_feet, 3] (cm, +Y up); (nan, 0) without swings."""
    if feet_cm.shape[0] < 4 or feet_cm.shape[1] == 0:
        return float("nan"), 0
    durations = []
    for f in range(feet_cm.shape[1]):
        x = gaussian_filter1d(feet_cm[:, f], params.smooth_s * fps, axis=0)
        speed = np.linalg.norm(np.diff(x, axis=0), axis=1)
        moving = speed > params.moving_fraction * np.percentile(speed, 95)
        edges = np.diff(np.concatenate([[0], moving.astype(int), [0]]))
        for start, end in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)):
            if start == 0 or end >= len(speed):
                continue                                    # cut by the clip's ends: length unknown
            lift = x[start: end + 1, 1].max() - min(x[start, 1], x[end, 1])
            travel = np.linalg.norm(x[end, [0, 2]] - x[start, [0, 2]])
            if lift > params.min_lift_cm and travel > params.min_travel_cm:
                durations.append((end - start) / fps)
    if not durations:
        return float("nan"), 0
    return float(np.percentile(durations, params.quantile)), len(durations)


def double_rate_warning(feet_cm: np.ndarray, fps: float, fps_option: str,
                        params: SwingParams = SWING) -> str | None:
    """The warning text when the steps are too quick for `fps`, else None."""
    swing, n = swing_time_s(feet_cm, fps, params)
    if n < params.min_swings or not swing < params.short_swing_s:
        return None
    return (f"its steps swing in {swing:.2f} s (upper quartile of {n}) at {fps:g} fps, quicker than a human leg "
            f"swings (real takes: {params.short_swing_s:g} s and more): the frame rate may be twice "
            f"too high; if it was recorded at {fps / 2:g} fps give {fps_option} {fps / 2:g}")
