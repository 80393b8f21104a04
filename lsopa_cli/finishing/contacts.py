"""Step 1 of the feet: what touches the ground, around and inside the transition.

The span is A's last frames ``[0, t0)``, the transition ``[t0, t1)`` and B's first frames
``[t1, F)``. From the one foot-and-ground model (:mod:`lsopa_cli.body`) this step reads, per
leg: whether the foot is planted on A's last frame and on B's first (a contact within
``plant_edge_s`` of the edge counts), which of its points holds it, the contacts the method's own
frames make inside the transition, and the floor no foot point may go under.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..body import (
    Ground, _hysteresis, _runs, contact_ground, detect_point_contacts, foot_points, legs, planted_clearance, toe_offset,
)
from ..skeleton import Skeleton, global_transforms
from .params import DEFAULT, FinishingParams


@dataclass
class Plant:
    """A foot held on the ground: `point` (0 ankle, 1 toe point) at `position` [3] cm, over the
    span frames [start, end)."""
    point: int
    position: np.ndarray
    start: int
    end: int


@dataclass
class SpanContacts:
    legs: list                 # the skeleton's legs (lsopa_cli.body.Leg)
    points_cm: np.ndarray      # [F, L, 2, 3] decoded ankle and toe points
    foot_rot: np.ndarray       # [F, L, 3, 3] decoded global rotation of each foot (its ankle joint)
    toe_cm: np.ndarray         # [L, 3] the toe point in the ankle's frame (0 for a foot without one)
    hips_cm: np.ndarray        # [F, L, 3]
    leg_cm: np.ndarray         # [L] thigh + shin length
    ground: Ground             # A's ground (B stands on it too: it was placed there)
    floor_cm: np.ndarray       # [L, 2] no point of the transition goes under this
    planted_cm: np.ndarray     # [L, 2] each point's height when planted
    low: np.ndarray            # [F, L, 2] each point near its planted height (height only)
    stand_drop_cm: np.ndarray  # [L] the toe point's height above the ankle when the foot stands
    #                            flat: the median over the clips' frames with both points in contact
    step_speed_cm_s: float     # how fast a step's swing goes: the clips' own pace when they step
    #                            faster than FinishingParams.step_speed_cm_s (:func:`clips_pace`)
    a_plant: list              # [L] Plant or None: planted on A's last frame
    b_plant: list              # [L] Plant or None: planted on B's first frame
    inner: list                # [L] list of Plant: the method's own contacts in the transition


def _hold_point(planted: np.ndarray, height: np.ndarray) -> int | None:
    """Which point of a planted foot holds it: of its points in contact, the one nearest its own
    planted height (a foot rocked back on its heel: the heel); the ball on a tie (a flat foot),
    since holding it lets the heel roll."""
    if not planted.any():
        return None
    h = np.where(planted, height, np.inf)
    return 1 if h[1] <= h[0] else 0


def span_contacts(skeleton: Skeleton, rotations: np.ndarray, root_positions: np.ndarray, fps: float,
                  t0: int, t1: int, params: FinishingParams = DEFAULT) -> SpanContacts | None:
    """The contacts of a span (see the module docstring); None for a skeleton without legs or a
    span without frames of A, of B, or of the transition."""
    leg_list = legs(skeleton)
    n = len(rotations)
    if not leg_list or not (0 < t0 < t1 < n):
        return None
    cp = params.contact
    unit = skeleton.unit_cm
    g_rot, g_pos = global_transforms(skeleton, rotations, root_positions)
    pts = foot_points(skeleton, g_rot, g_pos, leg_list) * unit
    foot_rot = g_rot[:, [leg.ankle for leg in leg_list]]
    toe_cm = np.array([np.zeros(3) if (off := toe_offset(skeleton, leg)) is None else off * unit for leg in leg_list])
    hips = g_pos[:, [leg.hip for leg in leg_list]] * unit
    leg_cm = np.array([(np.linalg.norm(skeleton.offsets[leg.knee]) + np.linalg.norm(skeleton.offsets[leg.ankle]))
                       * unit for leg in leg_list])
    has_toe = np.array([leg.toe is not None or leg.ankle in skeleton.end_sites for leg in leg_list])

    ground = contact_ground(pts[:t0], fps, cp)
    real = np.r_[np.arange(t0), np.arange(t1, n)]
    clearance = planted_clearance(pts[real], ground.level_cm, cp)
    height = pts[..., 1] - ground.level_cm - clearance[None]
    on_a = detect_point_contacts(pts[:t0], ground.level_cm, fps, clearance=clearance, params=cp)
    on_b = detect_point_contacts(pts[t1:], ground.level_cm, fps, clearance=clearance, params=cp)
    on_all = detect_point_contacts(pts, ground.level_cm, fps, clearance=clearance, params=cp)
    for c in (on_a, on_b, on_all):
        c[:, ~has_toe, 1] = False
    always = np.ones_like(height, dtype=bool)
    low = _hysteresis(height < cp.height_on_cm, height < cp.height_off_cm, always, always)

    # No point under the clips' floor, nor under its own height at the seams when it is lower
    # there already (lifting it would jump at the seam).
    floor = np.minimum(np.minimum(ground.floor_cm, pts[t0 - 1, :, :, 1]), pts[t1, :, :, 1])

    edge = max(1, int(round(params.plant_edge_s * fps)))
    a_plant, b_plant, inner = [], [], []
    min_run = max(1, int(round(cp.min_contact_s * fps)))
    for li in range(len(leg_list)):
        p = _hold_point(on_a[-edge:, li].any(axis=0), height[t0 - 1, li])
        a_plant.append(None if p is None else Plant(p, pts[t0 - 1, li, p].copy(), t0 - 1, t0))
        p = _hold_point(on_b[:edge, li].any(axis=0), height[t1, li])
        b_plant.append(None if p is None else Plant(p, pts[t1, li, p].copy(), t1, t1 + 1))
        runs = []
        for s, e in _runs(on_all[:, li].any(axis=1)):
            s, e = max(int(s), t0), min(int(e), t1)
            if e - s < min_run or s == t0 or e == t1:      # runs reaching a seam are the edge plants
                continue
            p = int(on_all[s:e, li, 1].sum() >= on_all[s:e, li, 0].sum()) if has_toe[li] else 0
            pos = pts[s:e, li, p].mean(axis=0)
            pos[1] = pts[s:e, li, p, 1].min()                 # planted: at its lowest
            runs.append(Plant(p, pos, s, e))
        inner.append(runs)
    planted = ground.level_cm + clearance
    both = np.concatenate([on_a, on_b]).all(axis=2)                                  # [real, L]
    drop = pts[real, :, 1, 1] - pts[real, :, 0, 1]
    stand = np.array([float(np.median(drop[both[:, li], li])) if both[:, li].any() else
                      float(planted[li, 1] - planted[li, 0]) for li in range(len(leg_list))])
    pace = max(params.step_speed_cm_s,
               clips_pace([(pts[:t0, :, 0], on_a), (pts[t1:, :, 0], on_b)], fps, params))
    return SpanContacts(leg_list, pts, foot_rot, toe_cm, hips, leg_cm, ground, floor,
                        planted, low, stand, pace, a_plant, b_plant, inner)


def clips_pace(windows, fps: float, params: FinishingParams = DEFAULT) -> float:
    """The median mean speed (cm/s) of the clips' own steps: over each window's (ankles [n, L, 3],
    point contacts [n, L, 2]) swings that start and end inside it and cover over step_min_cm,
    the ankle's horizontal way from lift-off to landing over the time between. 0 when the clips
    take no such step (a walk steps at 250-330 cm/s; a step across a room to dance, far slower)."""
    paces = []
    for ankles, contact in windows:
        down = contact.any(axis=2)
        for li in range(down.shape[1]):
            for s, e in _runs(~down[:, li]):
                s, e = int(s), int(e)
                if s == 0 or e == len(down):
                    continue
                way = float(np.linalg.norm((ankles[e, li] - ankles[s - 1, li])[[0, 2]]))
                if way > params.step_min_cm:
                    paces.append(way * fps / (e - s + 1))
    return float(np.median(paces)) if paces else 0.0


def ankles_apart_cm(c: SpanContacts, t0: int, t1: int, params: FinishingParams = DEFAULT) -> float:
    """How far apart (horizontally, cm) two ankles keep in the transition: legs_apart x the
    closest the clips' own ankles come in the span's frames of A and B."""
    real = np.r_[np.arange(t0), np.arange(t1, len(c.points_cm))]
    gap = np.linalg.norm((c.points_cm[real, 1, 0] - c.points_cm[real, 0, 0])[:, [0, 2]], axis=1)
    return params.legs_apart * float(gap.min())
