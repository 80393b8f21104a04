"""The feet of a transition: contacts -> plan -> targets -> IK.

:mod:`.contacts` reads what touches the ground at the seams and inside the transition,
:mod:`.plan` decides per foot when it is planted, when it steps and when it moves freely,
:mod:`.targets` turns the plan into ankle positions, and :mod:`.ik` bends each leg to reach
them (hip and knee turn, bone lengths stay exact, each foot keeps its decoded orientation).
"""

from __future__ import annotations

import numpy as np

from ..skeleton import Skeleton
from .contacts import span_contacts
from .ik import solve_leg
from .params import DEFAULT, FinishingParams
from .plan import plan_feet
from .targets import ankle_targets


def place_feet(skeleton: Skeleton, rotations: np.ndarray, root_positions: np.ndarray, fps: float,
               t0: int, t1: int, params: FinishingParams = DEFAULT, return_plan: bool = False):
    """Local rotations [F, J, 3, 3] of the span (A's frames [0, t0), the transition [t0, t1), B's
    [t1, F)) with the transition's legs solved onto the planned foot targets; A's and B's frames
    come back bit for bit, as does a skeleton without legs. With `return_plan`, returns
    (rotations, (contacts, plans, targets)) for inspection (None for no legs)."""
    out = np.array(rotations, dtype=float)
    c = span_contacts(skeleton, out, root_positions, fps, t0, t1, params)
    if c is None:
        return (out, None) if return_plan else out
    unit = skeleton.unit_cm
    plans = plan_feet(c, np.asarray(root_positions, float) * unit, t0, t1, fps, params)
    targets = ankle_targets(c, plans, t0, t1, fps, params)
    for li, leg in enumerate(c.legs):
        change = np.linalg.norm(targets[:, li] - c.points_cm[:, li, 0], axis=1) > 1e-9
        change[:t0] = False
        change[t1:] = False
        if change.any():
            out = solve_leg(skeleton, out, root_positions, leg, targets[:, li] / unit, change,
                            soft=params.soft_reach)
    return (out, (c, plans, targets)) if return_plan else out
