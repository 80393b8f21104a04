"""--search's cut, judged by the transition it makes.

The matching cost (transition.search) finds frames of A and B that look alike; whether leaving
and entering there makes a better transition than the clips' own ends shows only in the finished
transition. Taken as it came, the best-matching cut made the 56 transitions of each pairs suite
better on average on some of the animator's measures and worse on others (0.3.14: on the
validation suite the legs and the seam acceleration; on the pairs whose ends are mid-motion, the
novelty), and no change to the cost fixed that without losing elsewhere. So the search proposes
and the transition decides: solve makes and finishes the transition of each candidate cut, best
match first, and keeps the first that is

* no worse than the ends' transition on any of the animator's measures (``JUDGED``: what a person
  keeping or rejecting it looks at, evaluation.animator), and
* within every acceptance limit (evaluation.pairs.LIMITS) the ends' transition is within,

or else the ends. The measures are the ones `lsopa evaluate` reports, on the frames `lsopa
blend` writes (A's last and B's first 2 s as yardsticks), so a cut kept is never a worse
transition by them.
"""

from __future__ import annotations

import numpy as np

from ..evaluation.animator import MEASURES
from ..evaluation.pairs import checks, measure_motion
from ..finishing import finish_transition
from ..skeleton import Motion
from .gap import blend_gap, given_gap

# The animator's measures and which way is better (+1: higher, -1: lower).
JUDGED = {"novelty_ratio": -1, "legs_ratio": +1, "root_dip_pct": -1, "seam_acc_ratio": -1, "still_s": -1}


def judged_figures(a: Motion, b: Motion, rotations, root_positions, n_frames: int, feet: bool,
                   place_b: bool = True):
    """(figures, {limit: met}) of the output export makes of a pose method's transition
    (rotations [K, J, 3, 3], root positions [K, 3]) between A and B as cut (B at A's rate): B
    placed as export places it, the transition finished when export.feet is on; N' = n_frames."""
    gap = (blend_gap if place_b else given_gap)(a, b, len(rotations))       # as export makes it
    if feet:
        rotations, root_positions = finish_transition(gap, rotations, root_positions)
    motion = Motion(a.skeleton, np.concatenate([a.rotations, rotations, gap.b_rotations]),
                    np.concatenate([a.root_positions, root_positions, gap.b_root]), a.fps)
    t0 = a.n_frames
    figures = measure_motion(motion, t0, t0 + len(rotations), MEASURES.window_s)
    return figures, checks(figures, int(n_frames))


def no_worse(judged, ends) -> bool:
    """Whether (figures, checks) `judged` is no worse than `ends` on every JUDGED measure and
    meets every limit `ends` meets."""
    (f, met), (f0, met0) = judged, ends
    return (all((f[k] - f0[k]) * better >= 0.0 for k, better in JUDGED.items())
            and all(met[k] for k, ok in met0.items() if ok))


def choose_cut(cuts, make, judge):
    """(transition, how many better-matching cuts were declined) for `cuts` (best match first,
    the clips' ends last): the first cut whose transition ``make(cut)`` is :func:`no_worse` by
    ``judge(transition)`` than the ends', else the ends'."""
    *moved, ends = cuts
    at_ends = make(ends)
    reference = judge(at_ends)
    for declined, cut in enumerate(moved):
        trans = make(cut)
        if no_worse(judge(trans), reference):
            return trans, declined
    return at_ends, len(moved)
