"""Finishing applied to every transition method's output: joint range, root, feet.

One design, in four steps, each a module, all constants in :class:`.params.FinishingParams`:

1. :mod:`.limits`: each joint's rotation stays within the range the clips use next to the gap;
2. :mod:`.ground`: the root stands on the clips' ground and stays within their heights;
3. the feet (:mod:`.feet`): contacts (:mod:`.contacts`, from the one foot-and-ground model
   :mod:`lsopa_cli.body`) -> a plan per foot (:mod:`.plan`: plants, steps, free motion, the
   legs taking turns) -> ankle targets (:mod:`.targets`) -> two-bone IK (:mod:`.ik`).

All functions are pure numpy/scipy on the arrays of :mod:`lsopa_cli.skeleton` (+Y up). A's and
B's frames are never changed.
"""

import numpy as np

from .feet import place_feet
from .ground import ground_root, keep_root_in_range
from .ik import set_global_rotation, solve_leg, two_bone_ik
from .limits import clamp_to_clips
from .params import DEFAULT, FinishingParams

__all__ = [
    "FinishingParams", "DEFAULT", "finish_transition", "place_feet", "ground_root",
    "keep_root_in_range", "clamp_to_clips", "two_bone_ik", "solve_leg", "set_global_rotation",
]


def finish_transition(gap, rotations: np.ndarray, root: np.ndarray,
                      params: FinishingParams = DEFAULT) -> tuple[np.ndarray, np.ndarray]:
    """The K transition frames' local rotations [K, J, 3, 3] and root positions [K, 3], finished.
    `gap` is the lsopa_cli.transition.gap.Gap the frames fill; the steps see A's last and B's
    first `params.context_s` with them."""
    n = int(round(params.context_s * gap.fps))
    a_rot, a_root = gap.a_rotations[-n:], gap.a_root[-n:]
    b_rot, b_root = gap.b_rotations[:n], gap.b_root[:n]
    span_rot = np.concatenate([a_rot, rotations, b_rot])
    span_root = np.concatenate([a_root, root, b_root])
    t0, t1 = len(a_rot), len(a_rot) + len(rotations)
    span_rot = clamp_to_clips(span_rot, t0, t1, gap.fps, params.limits_margin_deg, params.context_s)
    span_root = ground_root(gap.skeleton, span_rot, span_root, gap.fps, t0, t1, params)
    span_root = keep_root_in_range(span_root, t0, t1, gap.fps, params)
    span_rot = place_feet(gap.skeleton, span_rot, span_root, gap.fps, t0, t1, params)
    return span_rot[t0:t1], span_root[t0:t1]
