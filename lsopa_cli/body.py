"""The body's contact with the world: its feet, its ground, and when a foot is on it.

This is the one model of feet and ground that every part of lsopa uses: the finishing step, B's
placement in a blend, the plausibility metrics, the transition table and the preview. Nothing
finds feet by joint names (a walk with joints named ``fuss``/``zehen`` has feet too) and nothing
takes a clip's single lowest frame for its ground (one deep plie would sink a whole clip).

* **Feet** (:func:`legs`, :func:`foot_points`): found from the hierarchy, on any skeleton.
* **Contacts** (:func:`detect_point_contacts`): a foot point is on the ground when it is low and
  slow, with hysteresis; the thresholds are :class:`ContactParams`.
* **Ground** (:func:`clip_ground`): the level a clip's feet stand at *when in contact*: the median
  height of the lowest contacting foot point over the frames with a contact, and its floor (a low
  percentile of the same heights: how deep the clip's own contacts go).

Legs are found the same way for every skeleton style (CMU ASF ``lfemur/ltibia/lfoot/ltoes``,
MotionBuilder BVH ``LeftUpLeg/LeftLeg/LeftFoot/LeftToeBase``, 3dsMax BVH
``LeftHip/LeftKnee/LeftAnkle/LeftToe``, DAZ BVH ``lThigh/lShin/lFoot`` with no toe joint): walk
from the root to every leaf that ends low in the rest pose and take, along that path, the two
consecutive bones that both point down and are together the longest: the thigh and the shin. The
joint where the thigh starts is the hip, the next the knee, the next the ankle; the ankle's child
on the path (if any) is the toe. A skeleton where no such chain exists has no legs, and the
finishing step then leaves its motion alone.

Each foot has two contact points: the ankle (the heel's stand-in) and the toe point (the toe
joint, i.e. the ball of the foot; for a leg without a toe joint, the ankle's End Site). A point
is in contact when it is low and slow (sideways, and not falling or rising); a foot (leg) is in
contact when either point is.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from . import filters
from .skeleton import Skeleton, global_transforms

@dataclass(frozen=True)
class ContactParams:
    """When a foot point is on the ground. Measured on the real CMU takes 02_01 and 05_01 (walks)
    and 13_29 (standing exercises), ASF/AMC at 120 fps, by plotting each point's height and speed
    against the frames and reading the plants off by eye (:func:`detect_point_contacts` gives the
    figures behind each value). Heights are above the point's own planted height."""

    height_on_cm: float = 7.0      # a point becomes low within this of its own planted height
    height_off_cm: float = 9.0     # ... and stays low until it rises this far above it
    speed_on_cm_s: float = 20.0    # a point becomes still under this horizontal speed
    speed_off_cm_s: float = 40.0   # ... and stays still until it moves this fast (falling or
    #                                rising this fast it is never still: a foot landing or lifting)
    speed_smooth_s: float = 0.05   # moving-average window on the speed (marker noise)
    min_contact_s: float = 0.05    # contacts shorter than this are dropped (blips)
    min_gap_s: float = 0.05        # breaks in a contact shorter than this are filled
    clearance_percentile: float = 5.0   # a point's planted height: this percentile of its height
    max_clearance_cm: float = 12.0      # ... never more than this above the ground
    floor_percentile: float = 5.0  # a clip's floor: this percentile of its contact heights

    def __post_init__(self):
        if not (self.height_on_cm <= self.height_off_cm and self.speed_on_cm_s <= self.speed_off_cm_s):
            raise ValueError("contact thresholds: on <= off for height and speed")
        if min(self.speed_smooth_s, self.min_contact_s, self.min_gap_s) < 0:
            raise ValueError("contact durations must be >= 0")
        if not (0 <= self.clearance_percentile <= 50 and 0 <= self.floor_percentile <= 50):
            raise ValueError("contact percentiles must lie in 0..50")


CONTACT = ContactParams()


class Leg(NamedTuple):
    """Joint indices of one leg; ``toe`` is None for a skeleton whose foot has no toe joint."""
    hip: int
    knee: int
    ankle: int
    toe: int | None
    side: str = ""        # "left", "right", or "" when neither name nor geometry tells


# ---------------------------------------------------------------------------------------------
# Legs


def _rest_positions(skeleton: Skeleton) -> np.ndarray:
    """Rest-pose joint positions [J, 3] (identity local rotations, root at the origin)."""
    n = skeleton.n_joints
    rot = np.broadcast_to(np.eye(3), (1, n, 3, 3)).copy()
    return global_transforms(skeleton, rot, np.zeros((1, 3)))[1][0]


def _name_side(skeleton: Skeleton, joints) -> str:
    """'left'/'right' when the leg's joint names say so, else ''. Every CMU style prefixes
    Left/Right or l/L/r/R (``LeftUpLeg``, ``lfemur``, ``rThigh``); ``_l``/``.R`` suffixes are
    understood too. A bare l/r prefix counts only when nothing longer said otherwise."""
    votes = {"left": 0, "right": 0}
    for j in joints:
        name = skeleton.names[j].lower()
        if "left" in name or name.endswith(("_l", ".l")):
            votes["left"] += 2
        elif "right" in name or name.endswith(("_r", ".r")):
            votes["right"] += 2
        elif name.startswith("l") and not name.startswith("leg"):
            votes["left"] += 1
        elif name.startswith("r"):
            votes["right"] += 1
    if votes["left"] > votes["right"]:
        return "left"
    if votes["right"] > votes["left"]:
        return "right"
    return ""


def legs(skeleton: Skeleton) -> list[Leg]:
    """The legs of `skeleton`, left first: [] when no hip-knee-ankle chain is found.

    A leg is a path root -> ... -> hip -> knee -> ankle [-> toe] -> ... -> leaf where the leaf's
    rest-pose tip (its End Site if it has one) lies in the lowest quarter of the rest pose's
    height, and hip -> knee, knee -> ankle are the longest pair of consecutive bones on the path
    that both point down (each drops at least half its length). Bones after the ankle must be
    shorter than the shin (a foot, not another limb). Left/right comes from the joint names when
    the two legs disagree on them, else from the rest pose (the character faces +Z, so its left
    is +X).
    """
    parents = np.asarray(skeleton.parents)
    n = skeleton.n_joints
    if n < 3:
        return []
    rest = _rest_positions(skeleton)
    children = [[] for _ in range(n)]
    for j in range(n):
        if parents[j] >= 0:
            children[parents[j]].append(j)
    tips = {}
    for j in range(n):
        if not children[j]:
            tip = rest[j].copy()
            if j in skeleton.end_sites:
                tip = tip + np.asarray(skeleton.end_sites[j], dtype=float)
            tips[j] = tip
    all_y = np.concatenate([rest[:, 1], [t[1] for t in tips.values()]])
    low, high = all_y.min(), all_y.max()
    if high - low <= 0:
        return []
    found: dict[tuple[int, int, int], tuple[float, int | None]] = {}
    for leaf, tip in tips.items():
        if tip[1] > low + 0.25 * (high - low):
            continue
        path = [leaf]
        while parents[path[-1]] >= 0:
            path.append(int(parents[path[-1]]))
        path.reverse()                               # root ... leaf
        best = None
        # Bones path[i-1]->path[i] (thigh) and path[i]->path[i+1] (shin). The hip is never the
        # root: turning the root to move a foot would move the whole body.
        for i in range(2, len(path) - 1):
            a, b, c = path[i - 1], path[i], path[i + 1]
            up, lo = rest[b] - rest[a], rest[c] - rest[b]
            l1, l2 = np.linalg.norm(up), np.linalg.norm(lo)
            if l1 <= 0 or l2 <= 0 or -up[1] < 0.5 * l1 or -lo[1] < 0.5 * l2:
                continue
            after = path[i + 2:]
            foot = [np.linalg.norm(skeleton.offsets[k]) for k in after]
            if leaf in skeleton.end_sites:
                foot.append(np.linalg.norm(skeleton.end_sites[leaf]))
            if foot and max(foot) >= l2:
                continue
            if best is None or l1 + l2 > best[0]:
                best = (l1 + l2, a, b, c, path[i + 2] if len(path) > i + 2 else None)
        if best is None:
            continue
        key = best[1:4]
        toe = best[4]
        # Several low leaves under one ankle (e.g. toes with more than one joint): keep the toe
        # on the path of the lowest leaf.
        if key not in found or tip[1] < found[key][0]:
            found[key] = (tip[1], toe)
    if not found:
        return []
    out = []
    for (hip, knee, ankle), (_, toe) in found.items():
        out.append(Leg(hip, knee, ankle, toe))
    sides = [_name_side(skeleton, (leg.hip, leg.knee, leg.ankle)) for leg in out]
    if len(out) == 2 and set(sides) == {"left", "right"}:
        out = [leg._replace(side=s) for leg, s in zip(out, sides)]
    elif len(out) == 2:
        x = [rest[leg.ankle, 0] for leg in out]
        if x[0] != x[1]:
            left = int(np.argmax(x))
            out = [leg._replace(side="left" if k == left else "right") for k, leg in enumerate(out)]
    else:
        out = [leg._replace(side=s) for leg, s in zip(out, sides)]
    order = {"left": 0, "": 1, "right": 2}
    out.sort(key=lambda leg: (order[leg.side], -rest[leg.ankle, 0]))
    return out


def toe_offset(skeleton: Skeleton, leg: Leg) -> np.ndarray | None:
    """The toe point in the ankle's frame [3] (file units): the toe joint's OFFSET, or for a
    foot without a toe joint the ankle's End Site; None when the foot has neither."""
    if leg.toe is not None:
        return np.asarray(skeleton.offsets[leg.toe], dtype=float)
    site = skeleton.end_sites.get(leg.ankle)
    return None if site is None else np.asarray(site, dtype=float)


def foot_points(skeleton: Skeleton, global_rot: np.ndarray, global_pos: np.ndarray,
                leg_list: list[Leg]) -> np.ndarray:
    """[F, n_legs, 2, 3] ankle and toe point of every leg, in file units, from global rotations
    [F, J, 3, 3] and positions [F, J, 3]. A foot with no toe point repeats its ankle."""
    n_frames = global_pos.shape[0]
    out = np.empty((n_frames, len(leg_list), 2, 3))
    for k, leg in enumerate(leg_list):
        out[:, k, 0] = global_pos[:, leg.ankle]
        off = toe_offset(skeleton, leg)
        out[:, k, 1] = global_pos[:, leg.ankle] if off is None else \
            global_pos[:, leg.ankle] + global_rot[:, leg.ankle] @ off
    return out


def motion_foot_points_cm(skeleton: Skeleton, rotations: np.ndarray, root_positions: np.ndarray,
                          leg_list: list[Leg] | None = None) -> np.ndarray:
    """[F, n_legs, 2, 3] foot points in cm by forward kinematics of local rotations."""
    leg_list = legs(skeleton) if leg_list is None else leg_list
    g_rot, g_pos = global_transforms(skeleton, rotations, root_positions, [leg.ankle for leg in leg_list])
    return foot_points(skeleton, g_rot, g_pos, leg_list) * skeleton.unit_cm


# ---------------------------------------------------------------------------------------------
# Ground and contacts


def ground_level(positions_cm: np.ndarray, feet, percentile: float = 1.0) -> float:
    """Ground height (cm): a low percentile of each frame's lowest foot point.

    `positions_cm` is [F, J, 3] with `feet` joint indices, or directly points [F, ..., 3] with
    `feet` None. A low percentile rather than the minimum, so a few noisy frames (a toe marker
    dipping) do not sink the ground. Returns 0.0 when there are no feet.
    """
    pts = np.asarray(positions_cm, dtype=float)
    if feet is not None:
        feet = list(feet)
        if not feet:
            return 0.0
        pts = pts[:, feet]
    heights = pts[..., 1].reshape(pts.shape[0], -1)
    if heights.size == 0:
        return 0.0
    return float(np.percentile(heights.min(axis=1), percentile))


def planted_clearance(points_cm: np.ndarray, ground_cm: float, params: ContactParams = CONTACT) -> np.ndarray:
    """[n_legs, 2] each point's height above the ground when its foot is planted (cm).

    The ankle of a planted foot is several cm up (measured 3-7 cm on the CMU ASF subjects), the
    ball of the foot 0-3 cm: a single height threshold for both would either miss heel contacts
    or take a lifted toe for planted. A low percentile of the point's own height, capped so a clip
    where a foot never lands does not make every swing height count as planted.
    """
    h = points_cm[..., 1] - ground_cm
    c = np.percentile(h, params.clearance_percentile, axis=0)
    return np.clip(c, 0.0, params.max_clearance_cm)


def _hysteresis(low_on, low_off, slow_on, slow_off) -> np.ndarray:
    """Per column, a contact starts where (low_on & slow_on) and lasts while (low_off & slow_off)."""
    start = low_on & slow_on
    keep = low_off & slow_off
    shape = start.shape
    if shape[0] == 0:
        return np.zeros(shape, dtype=bool)
    start, keep = start.reshape(shape[0], -1), keep.reshape(shape[0], -1)
    # Frame f maps the state before it to keep[f] (in contact) or start[f] (not): where the two
    # agree it sets the state outright, where only start holds it flips it, where only keep
    # holds it leaves it. Frame 0 sets it to start[0]. So the state is the value set at the last
    # setting frame, flipped once per flipping frame since (cumulative sums, no frame loop).
    sets = keep == start
    sets[0] = True
    flips = np.cumsum(start & ~sets, axis=0)
    frame = np.arange(shape[0])[:, None]
    last = np.maximum.accumulate(np.where(sets, frame, 0), axis=0)
    since = flips - np.take_along_axis(flips, last, 0)
    return (np.take_along_axis(start, last, 0) ^ (since & 1).astype(bool)).reshape(shape)


def _runs(mask: np.ndarray):
    """(start, end) half-open runs of True in a 1-D bool array."""
    m = np.concatenate([[False], mask, [False]]).astype(np.int8)
    d = np.diff(m)
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def clean_runs(mask: np.ndarray, min_run: int, min_gap: int) -> np.ndarray:
    """Fill gaps shorter than `min_gap` between contacts, then drop contacts shorter than
    `min_run` frames (a 1-D bool array). Gaps at the array's ends are not gaps: kept."""
    out = mask.copy()
    runs = _runs(out)
    for (_, e0), (s1, _) in zip(runs[:-1], runs[1:]):
        if s1 - e0 < min_gap:
            out[e0:s1] = True
    for s, e in _runs(out):
        # A run touching either end of the array may continue outside it: not a blip.
        if e - s < min_run and s > 0 and e < len(out):
            out[s:e] = False
    return out


def horizontal_speed(points_cm: np.ndarray, fps: float, smooth_s: float = CONTACT.speed_smooth_s) -> np.ndarray:
    """Horizontal (XZ) speed in cm/s of points [F, ..., 3], central differences, then a centred
    moving average of `smooth_s` seconds (mocap marker noise alone is 5-15 cm/s frame to frame
    at 120 fps)."""
    return _smoothed_speed(points_cm, fps, smooth_s, [0, 2])


def vertical_speed(points_cm: np.ndarray, fps: float, smooth_s: float = CONTACT.speed_smooth_s) -> np.ndarray:
    """Vertical (Y) speed in cm/s of points [F, ..., 3], smoothed as :func:`horizontal_speed`."""
    return _smoothed_speed(points_cm, fps, smooth_s, [1])


def _smoothed_speed(points_cm: np.ndarray, fps: float, smooth_s: float, axes: list) -> np.ndarray:
    if points_cm.shape[0] < 2:
        return np.zeros(points_cm.shape[:-1])
    v = np.gradient(points_cm[..., axes], axis=0) * fps
    speed = np.linalg.norm(v, axis=-1)
    window = max(1, int(round(smooth_s * fps)))
    if window > 1:
        speed = filters.uniform_filter1d(speed, window, axis=0, mode="nearest")
    return speed


def detect_point_contacts(points_cm: np.ndarray, ground_cm: float, fps: float, *,
                          clearance: np.ndarray | None = None,
                          params: ContactParams = CONTACT) -> np.ndarray:
    """[F, n_legs, 2] contact of each foot point (ankle, toe) from points [F, n_legs, 2, 3] in cm.

    A point's height is measured above its own planted height (`clearance` [n_legs, 2] cm above
    `ground_cm`, estimated from these frames by :func:`planted_clearance` when None). A contact
    starts on a frame where the point is under `params.height_on_cm` and its horizontal speed
    under `params.speed_on_cm_s`, and lasts while it stays under `height_off_cm` and
    `speed_off_cm_s` (hysteresis: noise around one threshold does not make the contact flicker).
    A point moving up or down faster than `speed_off_cm_s` is not in contact (a foot landing or
    lifting straight). Then breaks shorter than `min_gap_s` are filled and contacts shorter than `min_contact_s`
    dropped.

    How the defaults were chosen, measured on CMU 02_01 and 05_01 (walks) and 13_29 (jumping
    jacks, twists, arm circles, toe touches, knee raises, squats), ASF/AMC at 120 fps, by plotting
    each point's height and speed against the frames and reading the plants off by eye:

    * speed: averaged over 0.05 s, a planted point moves 8 cm/s typically (marker noise; 95th
      percentile 25 cm/s in the walks, 16 cm/s in 13_29); a foot leaving the ground passes 40 cm/s
      within 2-4 frames and swings at 150-400 cm/s. On 20 cm/s, off 40 cm/s: a plant starts once
      the heel has stopped (at heel strike the ankle still rolls forward at 35-45 cm/s for about
      8 frames, so contacts start up to 0.07 s after the visible strike) and ends as the foot
      visibly leaves;
    * height: both walks drift upward over the take (the planted ankle of 02_01 is 4-5 cm higher
      at its end than at its start, 05_01 3 cm), so the height test has to absorb a few cm: on
      7 cm, off 9 cm above the point's own planted height (95th percentile of a contact's height
      5 cm, maximum 8.7 cm). A swinging foot clears these (its ankle peaks 13-20 cm above its
      planted height, its ball 7-12 cm) and moves fast while it passes them, which the speed
      test catches;
    * 0.05 s (6 frames at 120 fps) for blips and gaps: shorter than any real plant measured
      (0.55-0.67 s per step in the walks, 0.16-0.37 s on the ground between jumping-jack hops).

    With these, 02_01 and 05_01 have a foot down on every frame, steps alternate left/right, and
    13_29 has both feet down throughout its standing exercises (frames 468-2700).
    """
    points_cm = np.asarray(points_cm, dtype=float)
    n_frames = points_cm.shape[0]
    if n_frames == 0:
        return np.zeros(points_cm.shape[:-1], dtype=bool)
    p = params
    if clearance is None:
        clearance = planted_clearance(points_cm, ground_cm, p)
    h = points_cm[..., 1] - ground_cm - np.asarray(clearance)[None]
    speed = horizontal_speed(points_cm, fps, p.speed_smooth_s)
    raw = _hysteresis(h < p.height_on_cm, h < p.height_off_cm, speed < p.speed_on_cm_s, speed < p.speed_off_cm_s)
    # A point still falling onto the ground or rising off it is not planted, however slowly it
    # moves sideways: on uneven ground (a step down from a block) "low" alone does not tell.
    raw &= vertical_speed(points_cm, fps, p.speed_smooth_s) < p.speed_off_cm_s
    min_run = max(1, int(round(p.min_contact_s * fps)))
    min_gap = max(1, int(round(p.min_gap_s * fps)))
    flat = raw.reshape(n_frames, -1)
    for c in range(flat.shape[1]):
        flat[:, c] = clean_runs(flat[:, c], min_run, min_gap)
    return flat.reshape(raw.shape)


def detect_contacts(positions_cm: np.ndarray, leg_list: list[Leg], ground_cm: float, fps: float, *,
                    toe_points_cm: np.ndarray | None = None, clearance: np.ndarray | None = None,
                    return_points: bool = False, params: ContactParams = CONTACT):
    """[F, n_legs] bool: is each leg's foot on the ground, from global joint positions [F, J, 3] cm.

    A foot is in contact when its ankle or its toe point is (see :func:`detect_point_contacts` for
    the rule and the thresholds, `params`). The toe point is the toe
    joint; a leg without one uses `toe_points_cm` [F, n_legs, 3] when given (e.g. the ankle's
    End Site, see :func:`foot_points`), else only its ankle counts. With `return_points`, returns
    (leg contacts [F, n_legs], point contacts [F, n_legs, 2]).
    """
    positions_cm = np.asarray(positions_cm, dtype=float)
    n_frames = positions_cm.shape[0]
    pts = np.empty((n_frames, len(leg_list), 2, 3))
    has_toe = np.ones(len(leg_list), dtype=bool)
    for k, leg in enumerate(leg_list):
        pts[:, k, 0] = positions_cm[:, leg.ankle]
        if leg.toe is not None:
            pts[:, k, 1] = positions_cm[:, leg.toe]
        elif toe_points_cm is not None:
            pts[:, k, 1] = toe_points_cm[:, k]
        else:
            pts[:, k, 1] = positions_cm[:, leg.ankle]
            has_toe[k] = False
    point = detect_point_contacts(pts, ground_cm, fps, clearance=clearance, params=params)
    point[:, ~has_toe, 1] = False
    leg_contact = point.any(axis=2)
    return (leg_contact, point) if return_points else leg_contact


# ---------------------------------------------------------------------------------------------
# A clip's ground, and its feet in one object


class Ground(NamedTuple):
    """A clip's ground (cm, +Y up). ``level_cm``: where its feet stand when in contact (the median
    height of the lowest contacting foot point). ``floor_cm``: how deep its own contacts go (a low
    percentile of the same heights); nothing made for the clip should go under it."""
    level_cm: float
    floor_cm: float


def contact_ground(points_cm: np.ndarray, fps: float, params: ContactParams = CONTACT) -> Ground:
    """The :class:`Ground` of foot points [F, n_legs, 2, 3] (cm).

    Contacts are found relative to a provisional ground (a low percentile of each frame's lowest
    point; contact heights are measured above each point's own planted height, so it hardly
    matters), then the ground is read off the contact frames only: a clip that squats, kneels or
    plies once keeps its feet's level, and a clip that jumps is not judged by its flight. A clip
    with no contact at all (airborne throughout, or no feet) falls back to its lowest points.
    """
    pts = np.asarray(points_cm, dtype=float)
    if pts.size == 0:
        return Ground(0.0, 0.0)
    heights = pts[..., 1].reshape(len(pts), -1)
    low = heights.min(axis=1)
    provisional = float(np.percentile(low, params.floor_percentile))
    contact = detect_point_contacts(pts, provisional, fps, params=params).reshape(len(pts), -1)
    frames = contact.any(axis=1)
    if not frames.any():
        return Ground(provisional, float(low.min()))
    touching = np.where(contact[frames], heights[frames], np.inf).min(axis=1)
    return Ground(float(filters.median(touching)), float(np.percentile(touching, params.floor_percentile)))


@dataclass
class Feet:
    """A motion's feet: ``points_cm`` [F, n_legs, 2, 3] (ankle, toe point), ``contacts``
    [F, n_legs, 2] point contacts, and its :class:`Ground`."""
    legs: list
    points_cm: np.ndarray
    contacts: np.ndarray
    ground: Ground


def motion_feet(skeleton: Skeleton, rotations: np.ndarray, root_positions: np.ndarray, fps: float,
                params: ContactParams = CONTACT) -> Feet:
    """The :class:`Feet` of a motion given by local rotations [F, J, 3, 3] and root positions
    [F, 3] (file units). A skeleton without legs has no points, no contacts and a ground at the
    lowest joint."""
    leg_list = legs(skeleton)
    if not leg_list:
        pos = global_transforms(skeleton, rotations, root_positions)[1] * skeleton.unit_cm
        low = float(pos[..., 1].min()) if pos.size else 0.0
        return Feet([], np.zeros((len(rotations), 0, 2, 3)), np.zeros((len(rotations), 0, 2), bool),
                    Ground(low, low))
    pts = motion_foot_points_cm(skeleton, rotations, root_positions, leg_list)
    ground = contact_ground(pts, fps, params)
    contacts = detect_point_contacts(pts, ground.level_cm, fps, params=params)
    return Feet(leg_list, pts, contacts, ground)


# --- shins -----------------------------------------------------------------------------------------

def segment_gap(p0, p1, q0, q1) -> np.ndarray:
    """[..., 3] from the closest point of segment q0-q1 to the closest point of p0-p1 (3-D
    segments, arrays [..., 3]); its length is the segments' closest distance."""
    p0, p1, q0, q1 = (np.asarray(x, dtype=float) for x in (p0, p1, q0, q1))
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a = (d1 * d1).sum(-1)
    e = (d2 * d2).sum(-1)
    f = (d2 * r).sum(-1)
    c = (d1 * r).sum(-1)
    b = (d1 * d2).sum(-1)
    denom = a * e - b * b
    tiny = 1e-12
    # The closest points of the two lines, then clamped onto the segments (s, then t, then s again).
    s = np.where(denom > tiny, np.clip((b * f - c * e) / np.maximum(denom, tiny), 0, 1), 0.0)
    t = np.where(e > tiny, (b * s + f) / np.maximum(e, tiny), 0.0)
    t_c = np.clip(t, 0, 1)
    s = np.where(t != t_c, np.where(a > tiny, np.clip((b * t_c - c) / np.maximum(a, tiny), 0, 1), 0.0), s)
    gap = (p0 + d1 * s[..., None]) - (q0 + d2 * t_c[..., None])
    return gap


def segment_distance(p0, p1, q0, q1) -> np.ndarray:
    """[...] closest distance between 3-D segments p0-p1 and q0-q1 (arrays [..., 3])."""
    return np.linalg.norm(segment_gap(p0, p1, q0, q1), axis=-1)
