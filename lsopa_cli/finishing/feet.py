"""The feet of a transition: contacts -> plan -> targets -> IK.

:mod:`.contacts` reads what touches the ground at the seams and inside the transition,
:mod:`.plan` decides per foot when it is planted, when it steps and when it moves freely,
:mod:`.targets` turns the plan into ankle positions, and :mod:`.ik` bends each leg to reach
them (hip and knee turn, bone lengths stay exact, each foot keeps its decoded orientation).
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import maximum_filter1d, uniform_filter1d

from ..skeleton import Skeleton, global_transforms
from .contacts import span_contacts
from .ik import solve_leg
from .params import DEFAULT, FinishingParams
from .plan import plan_feet
from .targets import ankle_targets, held_frames

SHIN_SAMPLES = np.linspace(0.0, 1.0, 9)   # points along a shin where the legs' gap is measured


def shin_gap(positions_cm: np.ndarray, leg_list):
    """([F] closest distance between the two shins (knee-ankle) in cm, [F, 3] the direction from
    the first shin's closest point to the second's, [F] how far down the shins (0 knee, 1 ankle)
    the closest points lie), measured on points along each shin."""
    def shin(leg):
        k, a = positions_cm[:, leg.knee], positions_cm[:, leg.ankle]
        return k[:, None] + SHIN_SAMPLES[None, :, None] * (a - k)[:, None]
    s0, s1 = shin(leg_list[0]), shin(leg_list[1])
    diff = s1[:, None, :, :] - s0[:, :, None, :]                  # [F, 9, 9, 3]
    dist = np.linalg.norm(diff, axis=-1).reshape(len(diff), -1)
    best = dist.argmin(axis=1)
    way = diff.reshape(len(diff), -1, 3)[np.arange(len(diff)), best]
    along = 0.5 * (SHIN_SAMPLES[best // len(SHIN_SAMPLES)] + SHIN_SAMPLES[best % len(SHIN_SAMPLES)])
    return dist[np.arange(len(diff)), best], way, along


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
    solved = _solve(skeleton, out, root_positions, c, targets, t0, t1, params)
    if len(c.legs) == 2:
        # The ankles are kept apart by the targets, but a swinging knee can still pass through
        # the standing shin: where the shins come closer than legs_apart of the clips' closest
        # approach, the free foot's target moves away by the shortfall (smoothed, scaled by how
        # far down the shin the closest point lies, since the ankle's move reaches it only that
        # much), and the legs are solved again, a few rounds.
        held = held_frames(plans, len(out), t0, t1)
        share = np.stack([~held[:, 0], ~held[:, 1]], axis=1).astype(float)
        share /= np.maximum(share.sum(axis=1, keepdims=True), 1.0)
        width = max(1, int(round(params.blend_min_s * fps)))
        least = None
        for _ in range(params.legs_rounds):
            pos = global_transforms(skeleton, solved, root_positions)[1] * unit
            gap, way, along = shin_gap(pos, c.legs)
            if least is None:
                least = params.legs_apart * float(np.r_[gap[:t0], gap[t1:]].min())
            short = np.zeros(len(gap))
            short[t0:t1] = np.maximum(0.0, least - gap[t0:t1]) / np.maximum(along[t0:t1], 0.25)
            if not short.any():
                break
            short = uniform_filter1d(maximum_filter1d(short, width), width)
            short[:t0] = short[t1:] = 0.0
            way[:, 1] = 0.0
            way /= np.maximum(np.linalg.norm(way, axis=1, keepdims=True), 1e-9)
            targets = targets.copy()
            targets[:, 0] -= (short * share[:, 0])[:, None] * way
            targets[:, 1] += (short * share[:, 1])[:, None] * way
            solved = _solve(skeleton, out, root_positions, c, targets, t0, t1, params)
    return (solved, (c, plans, targets)) if return_plan else solved


def _solve(skeleton, rotations, root_positions, c, targets, t0: int, t1: int, params) -> np.ndarray:
    """The legs solved onto the ankle targets [F, L, 3] (cm) on the transition frames."""
    out = rotations
    for li, leg in enumerate(c.legs):
        change = np.linalg.norm(targets[:, li] - c.points_cm[:, li, 0], axis=1) > 1e-9
        change[:t0] = False
        change[t1:] = False
        if change.any():
            out = solve_leg(skeleton, out, root_positions, leg, targets[:, li] / skeleton.unit_cm, change,
                            soft=params.soft_reach)
    return out
