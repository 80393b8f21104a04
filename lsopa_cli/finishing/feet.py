"""The feet of a transition: contacts -> plan -> targets -> IK.

:mod:`.contacts` reads what touches the ground at the seams and inside the transition,
:mod:`.plan` decides per foot when it is planted, when it steps and when it moves freely,
:mod:`.targets` turns the plan into ankle positions, and :mod:`.ik` bends each leg to reach
them (hip and knee turn, bone lengths stay exact, each foot keeps its decoded orientation).
"""

from __future__ import annotations

import numpy as np

from ..body import _runs, segment_gap
from ..skeleton import Skeleton, global_transforms
from .contacts import span_contacts
from .ik import solve_leg, swivel_leg
from .params import DEFAULT, FinishingParams
from .plan import plan_feet
from .targets import ankle_targets, bow_direction, bow_weights, foot_orientations, hips_side, pace_knees

def shin_gap(positions_cm: np.ndarray, leg_list):
    """([F] closest distance between the two shins (knee-ankle segments) in cm, [F, 3] the
    direction from the first shin's closest point to the second's): exactly, as the legs
    measure judges them (points sampled along the shins miss a crossing between samples)."""
    k0, a0 = positions_cm[:, leg_list[0].knee], positions_cm[:, leg_list[0].ankle]
    k1, a1 = positions_cm[:, leg_list[1].knee], positions_cm[:, leg_list[1].ankle]
    way = segment_gap(k1, a1, k0, a0)
    return np.linalg.norm(way, axis=-1), way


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
    feet_rot = foot_orientations(c, plans, t0, t1, fps, params)
    targets = ankle_targets(c, plans, t0, t1, fps, params, feet_rot)
    solved = _solve(skeleton, out, root_positions, c, targets, feet_rot, t0, t1, fps, params)
    if len(c.legs) == 2:
        solved, targets = _shins_apart(skeleton, out, solved, root_positions, c, plans, targets, feet_rot,
                                       t0, t1, fps, params)
    return (solved, (c, plans, targets)) if return_plan else solved


def _shins_apart(skeleton, rotations, solved, root_positions, c, plans, targets, feet_rot, t0: int, t1: int,
                 fps: float, params):
    """The ankle targets keep the ankles apart, but a swinging knee can still pass through the
    standing shin. Where the shins come closer than legs_apart of the clips' closest approach,
    each moving (swinging or free) stretch of the foot concerned bows out, horizontally away from
    the other shin (:func:`_apart`), by its largest shortfall over the frames that fall
    short, fading in and out like any correction within the stretch (so the foot still leaves
    and lands on its spots), and the legs are solved
    again, for legs_rounds rounds at most. A stretch's bow is capped at twice the gap the shins
    must keep."""
    unit = skeleton.unit_cm
    stretches = [[(ph.start, ph.end) for ph in phases if ph.kind != "plant"] for phases in plans]
    bow = np.zeros((len(solved), 2, 3))
    least = None
    moved = targets
    for _ in range(params.legs_rounds):
        pos = global_transforms(skeleton, solved, root_positions)[1] * unit
        gap, way = shin_gap(pos, c.legs)
        if least is None:
            least = params.legs_apart * float(np.r_[gap[:t0], gap[t1:]].min())
        short = _shortfall(gap, least, t0, t1, params)
        if short is None:
            break
        for li in range(2):
            for s, e in stretches[li]:
                worst = s + int(np.argmax(short[s:e]))
                if short[worst] <= 0:
                    continue
                close = np.flatnonzero(short[s:e] > 0) + s
                away = _apart(way, int(close[0]), int(close[-1]) + 1, least, c, (s, e)) * (1.0 if li == 1 else -1.0)
                free = np.zeros(len(solved), dtype=bool)
                free[s:e] = True
                w = bow_weights(free, int(close[0]), int(close[-1]) + 1, 1.5 * short[worst], fps, params)
                bow[:, li] += (1.5 * short[worst] * w)[:, None] * away
                size = np.linalg.norm(bow[s:e, li], axis=1, keepdims=True)
                bow[s:e, li] *= np.minimum(1.0, 2 * least / np.maximum(size, 1e-9))
        moved = targets + bow
        solved = _solve(skeleton, rotations, root_positions, c, moved, feet_rot, t0, t1, fps, params)
    if least is not None and least > 0:
        solved = _knees_apart(skeleton, solved, root_positions, c, least, t0, t1, fps, params)
    return solved, moved


def _shortfall(gap: np.ndarray, least: float, t0: int, t1: int, params) -> np.ndarray | None:
    """[F] how much closer than `least` the shins come on each transition frame (0 elsewhere);
    None when no frame falls short by more than legs_close of it (done)."""
    short = np.zeros(len(gap))
    short[t0:t1] = np.maximum(0.0, least - gap[t0:t1])
    return None if short.max() < params.legs_close * least else short


def _apart(way: np.ndarray, s: int, e: int, least: float, c=None, stretch=None) -> np.ndarray:
    """[3] horizontal unit direction that takes the second shin away from the first over a run
    [s, e) of close frames, from their offsets `way` [F, 3] (:func:`shin_gap`), chosen as the
    ankles make way (:func:`.targets.bow_direction`): with the contacts `c` and the moving foot's
    `stretch` (start, end) given, a leg swinging past the other goes round it on its hip's side;
    else their offset where they come closest, or across their relative motion where they cross
    (a shin swinging past the other along the way they both lean: pushed back along that way it
    would only pass later)."""
    lo, hi = max(s - 1, 0), min(e + 1, len(way))
    side = step = None
    if c is not None and stretch is not None:
        side = hips_side(c, lo, hi)
        step = (way[min(stretch[1], len(way) - 1)] - way[max(stretch[0] - 1, 0)])[[0, 2]]
    u = bow_direction(way[lo:hi][:, [0, 2]], least, side, step)
    return np.array([u[0], 0.0, u[1]])


def _knees_apart(skeleton, solved, root_positions, c, least: float, t0: int, t1: int, fps: float, params):
    """Where the shins still come closer than `least` after the bows (which cannot fade in next
    to a plant: a foot leaving or landing beside the other leg), both knees turn out about their
    hip-ankle lines, each by half the shortfall, away from the other shin (:func:`_apart`); the
    turn fades in and out like any correction within the transition, and the feet stay exactly
    where they are. For legs_rounds rounds at most, each knee's turn capped at knee_turn_deg."""
    unit = skeleton.unit_cm
    inside = np.zeros(len(solved), dtype=bool)
    inside[t0:t1] = True
    cap = np.radians(params.knee_turn_deg)
    angles = np.zeros((len(solved), 2))
    out = solved
    for _ in range(params.legs_rounds):
        pos = global_transforms(skeleton, out, root_positions)[1] * unit
        gap, way = shin_gap(pos, c.legs)
        short = _shortfall(gap, least, t0, t1, params)
        if short is None:
            break
        for s, e in _runs(short > 0):
            s, e = int(s), int(e)
            worst = s + int(np.argmax(short[s:e]))
            for li, leg in enumerate(c.legs):
                away = _apart(way, s, e, least) * (1.0 if li == 1 else -1.0)
                hip, knee, ankle = pos[worst, leg.hip], pos[worst, leg.knee], pos[worst, leg.ankle]
                axis = (ankle - hip) / max(float(np.linalg.norm(ankle - hip)), 1e-9)
                # The knee's motion per radian of turn; a shin's point half way down moves half
                # as much (the ankle stays), and the rounds make up for the guess.
                move = np.cross(axis, knee - hip)
                along = float(move @ away) / 2
                if abs(along) < 1e-6:
                    continue
                turn = float(np.clip((short[worst] / 2) / along, -cap, cap))
                # Faded over what the knee's own displacement takes.
                w = bow_weights(inside, s, e, abs(turn) * float(np.linalg.norm(move)), fps, params)
                angles[:, li] += w * turn
        angles = np.clip(angles, -cap, cap)
        out = solved
        for li, leg in enumerate(c.legs):
            out = swivel_leg(skeleton, out, root_positions, leg, angles[:, li])
    return out


def _solve(skeleton, rotations, root_positions, c, targets, feet_rot, t0: int, t1: int, fps: float,
           params) -> np.ndarray:
    """The legs solved onto the ankle targets [F, L, 3] (cm) on the transition frames, each foot
    turned to its orientation [F, L, 3, 3], the knees paced (:func:`.targets.pace_knees`)."""
    out = rotations
    unit = skeleton.unit_cm
    thigh = np.array([np.linalg.norm(skeleton.offsets[leg.knee]) * unit for leg in c.legs])
    shin = np.array([np.linalg.norm(skeleton.offsets[leg.ankle]) * unit for leg in c.legs])
    targets = pace_knees(targets, c, thigh, shin, t0, t1, fps, params)
    for li, leg in enumerate(c.legs):
        change = np.linalg.norm(targets[:, li] - c.points_cm[:, li, 0], axis=1) > 1e-9
        change |= np.abs(feet_rot[:, li] - c.foot_rot[:, li]).max(axis=(1, 2)) > 1e-12
        change[:t0] = False
        change[t1:] = False
        if change.any():
            out = solve_leg(skeleton, out, root_positions, leg, targets[:, li] / skeleton.unit_cm, change,
                            foot_rotations=feet_rot[:, li], soft=params.soft_reach)
    return out
