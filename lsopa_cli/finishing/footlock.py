"""Foot locking across a transition: planted feet stay planted, B's plants land where B needs
them, and no foot goes under the ground.

The input is one span of frames: some of A's last frames ``[0, t0)``, the transition
``[t0, t1)`` and some of B's first frames ``[t1, F)``. Only the transition frames change. Per leg,
a set of locks is built, each holding one foot point (the ankle, or the ball of the foot when it
is the one in contact) at a position:

* A's lock: a foot in contact on A's last frame (or within PLANT_EDGE_S of it) stays exactly
  where A left it, held by its toe point or, when the foot is rocked back onto its heel, by its
  ankle (_plant_point), from t0 for as long as the decoded foot stays low (its height alone: a
  decoded foot that slides is what this step is for, so its speed cannot be what ends the lock)
  and the leg can reach;
* B's lock: a foot in contact on B's first frame (or within PLANT_EDGE_S of it) is held at B's
  position for the frames before t1 where the decoded foot is low and the leg can reach, so it
  lands where B needs it;
* inner locks: contacts detected on the decoded transition itself (low and slow), each held at
  its point's mean position along the ground, at its lowest (planted) height.

A lock holds the point's place on the ground and keeps it from sinking below the lock's height,
but lets it rise with the decoded foot: a foot lifts off, and lands, when the decoded one does.

Between locks the correction fades: the foot follows its free (decoded) motion plus the offset
it had at the lock's edge, weighted by a smoothstep over a few frames (a *ramp*), long enough
that the fading adds at most ``max_blend_speed_cm_s`` to the foot's own speed, so a lock never
takes hold or lets go with a pop. In a gap too short for two ramps the offset of one lock turns
into the next one's. A lock is shortened where its ramp would not fit before B's (or after A's)
frames, or where two locks' offsets are too far apart for the gap between them. When A's and B's
locks of one foot meet (the decoded foot never lifts), they become one lock from A's position to
B's: a step (lift, swing, land, the legs taking turns) when the two plants are more than STEP_CM
apart, else a slide in step with the decoded foot's own horizontal path.

Then each ankle target is raised where any foot point would be under the ground (or, between two
locks whose spots are over STEP_CM apart, not clear of it by a step's lift), the legs are
solved with :func:`lsopa_cli.finishing.ik.solve_leg`, and each foot keeps its decoded global
rotation (so holding one point holds the whole foot, and the foot's own roll stays the decoded
one).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy.ndimage import distance_transform_edt, uniform_filter1d
from scipy.spatial.transform import Rotation

from ..skeleton import Skeleton, global_transforms
from ..motion_ops import smoothstep
from .contacts import (
    CONTACT, _hysteresis, _runs, detect_point_contacts,
    foot_points, legs as find_legs, planted_clearance,
)
from .ik import SLACK, set_global_rotation, solve_leg

BLEND_S = 0.08                  # shortest ramp into or out of a lock, seconds
MAX_BLEND_SPEED_CM_S = 100.0    # what a ramp may add to the foot's speed
REACH_MARGIN = 1e-4             # a lock needs the ankle within (1 - this) of the straight leg
SOFT_REACH = 0.02                # the last 2% of a leg's reach is approached softly (ik.two_bone_ik)
STEP_CM = 5.0                   # a foot whose A and B plants lie further apart takes a step
STEP_LIFT = (6.0, 12.0, 0.3)    # a step's lift: 0.3 x its length, within 6..12 cm
STEP_STRAIGHT_CM = 2.0         # a step rises and lands straight up and down over its lowest 2 cm
STEP_SWING_S = 0.3              # a step's swing (or a ramp that carries the foot over STEP_CM) lasts this
STEP_SPEED_CM_S = 150.0         # ... or longer, for a step too long to make at this mean speed
TOE_RAISED_CM = 1.5             # a toe this much higher over its plant than the heel: hold the heel
PLANT_EDGE_S = 0.05             # a contact this near A's last (B's first) frame is a plant on it


def _edge_plants(contacts: np.ndarray | None, fps: float, last: bool) -> np.ndarray | None:
    """[L, 2] points planted on the clip's edge frame (A's last when `last`, else B's first):
    in contact on one of its frames within PLANT_EDGE_S of that edge. The contact detector
    judges an edge frame's speed from one side only, so a foot that lands on B's second frame
    (or lifts on A's second-to-last) would otherwise count as moving, get no lock, and glide."""
    if contacts is None:
        return None
    k = max(1, int(round(PLANT_EDGE_S * fps)))
    return (contacts[-k:] if last else contacts[:k]).any(axis=0)


def _plant_point(planted: np.ndarray, height: np.ndarray) -> int:
    """Which of a foot's points [2] (0 ankle, 1 toe point) its plant holds: the toe point when it
    is in contact (holding the ball of the foot holds a flat or rolling foot best), unless the
    ankle is in contact too and the toe stands over TOE_RAISED_CM higher above its own planted
    height (`height`, cm) than the ankle does: a foot rocked back onto its heel at A's end, whose
    raised toe, held, would keep the whole foot from settling."""
    if planted.all() and height[1] - height[0] > TOE_RAISED_CM:
        return 0
    return 1 if planted[1] else 0


def _step_windows(plants_a, plants_b, point_a, low, pts, t0: int, t1: int, fps: float) -> dict:
    """{leg: (start, end)}: the frames in which each leg that must step swings.

    A leg must step when it is planted on A's last and on B's first frame, its decoded foot never
    lifts in between (the two locks join), and the plants lie over STEP_CM apart. It swings while
    every other leg's decoded foot is down (the longest such run of the transition, or all of it
    when there is none), and legs that both must step take turns, in leg order, so one foot is
    always on the ground. A swing lasts what a step of its length takes (_swing_frames), in the
    middle of the run; only when the run is too short for them are the swings shortened to
    share it (a swing stretched over a long run would hold the foot up for seconds)."""
    if plants_a is None or plants_b is None or t1 <= t0:
        return {}
    steppers, swings = [], []
    for li in range(low.shape[1]):
        if not (plants_a[li].any() and plants_b[li].any()):
            continue
        p = point_a[li]
        apart = np.linalg.norm((pts[t1, li, p] - pts[t0 - 1, li, p])[[0, 2]])
        if low[t0:t1, li, p].all() and apart > STEP_CM:
            steppers.append(li)
            swings.append(_swing_frames(float(apart), fps))
    if not steppers:
        return {}
    others = [li for li in range(low.shape[1]) if li not in steppers]
    down = low[t0:t1][:, others].any(axis=-1).all(axis=-1) if others else np.ones(t1 - t0, dtype=bool)
    run = max(((int(a), int(b)) for a, b in _runs(down)), key=lambda r: r[1] - r[0], default=None)
    start, end = (t0 + run[0], t0 + run[1]) if run is not None and run[1] - run[0] >= 2 else (t0, t1)
    swings = np.asarray(swings, dtype=float) * min(1.0, (end - start) / sum(swings))
    edges = start + (end - start - swings.sum()) / 2.0 + np.concatenate([[0.0], np.cumsum(swings)])
    return {li: (edges[k], edges[k + 1]) for k, li in enumerate(steppers)}


def _swing_frames(length_cm: float, fps: float) -> float:
    """Frames a step of this length swings: STEP_SWING_S, longer for a step too long to make in
    it at STEP_SPEED_CM_S."""
    return max(STEP_SWING_S, length_cm / STEP_SPEED_CM_S) * fps


def _lift(length_cm: float) -> float:
    """How high a step of this length lifts the foot (STEP_LIFT)."""
    lo, hi, scale = STEP_LIFT
    return float(np.clip(scale * length_cm, lo, hi))


def _step(pa: np.ndarray, pb: np.ndarray, t0: int, t1: int, start: float, end: float) -> np.ndarray:
    """[t1 - t0, 3] positions of a foot point stepping from pa to pb over frames t0..t1-1:
    planted on pa until frame `start`, swinging until `end`, then planted on pb. The swing lifts
    by STEP_LIFT on a half sine; it moves along the ground with a smoothstep that runs only while
    the foot is over STEP_STRAIGHT_CM up, so it leaves and lands straight up and down instead of
    gliding its last centimetres over the floor."""
    lift = _lift(float(np.linalg.norm((pb - pa)[[0, 2]])))
    u = np.clip((np.arange(t0, t1) + 1.0 - start) / max(end - start, 1.0), 0.0, 1.0)   # 1 on end - 1
    straight = np.arcsin(min(1.0, STEP_STRAIGHT_CM / lift)) / np.pi     # where sin lifts it that high
    along = np.clip((u - straight) / (1.0 - 2.0 * straight), 0.0, 1.0)
    pos = pa[None] + smoothstep(along)[:, None] * (pb - pa)[None]
    pos[:, 1] += lift * np.sin(np.pi * u)
    return pos


@dataclass
class Lock:
    """One foot point held at `position` on span frames [start, end) (full weight)."""
    leg: int
    point: int                 # 0 ankle, 1 toe point
    start: int
    end: int
    position: np.ndarray       # [end - start, 3] cm (constant, except A-to-B slides)
    kind: str                  # "a", "b", "ab" or "inner"
    n_in: int = 0              # ramp frames before start
    n_out: int = 0             # ramp frames after end
    info: dict = field(default_factory=dict)

    def position_at(self, k: int) -> np.ndarray:
        """The lock position used on frame k (ramp frames use the nearest locked frame's)."""
        if self.end <= self.start:
            return self.position[0]
        return self.position[int(np.clip(k - self.start, 0, self.end - self.start - 1))]


def _ramp_weights(n: int, rising: bool) -> np.ndarray:
    """n weights strictly between 0 and 1 (the frames at 0 and 1 are outside the ramp)."""
    x = np.arange(1, n + 1) / (n + 1)
    return smoothstep(x if rising else 1.0 - x)


def _max_weight_step(n: int) -> float:
    """Largest frame-to-frame change of a ramp of n frames (from 0 before it to 1 after it)."""
    w = smoothstep(np.arange(n + 2) / (n + 1))
    return float(np.max(np.diff(w)))


def _ramp_length(offset_cm: float, n_min: int, limit: int, bound: float, n_step: int = 0) -> int | None:
    """Frames to fade an offset of `offset_cm` in or out within `limit` frames, adding at most
    `bound` cm per frame: `n_min` when that is enough (or all there is), longer when the offset
    needs it, None when it cannot fit. No offset needs no ramp. An offset over STEP_CM is carried
    as a step (the foot lifts on the way, see lock_feet), which takes at least `n_step` frames
    where they fit: a lift squeezed into a fast ramp is a hop that jerks the knee."""
    if offset_cm <= 1e-9:
        return 0
    if offset_cm > STEP_CM:
        n_min = max(n_min, n_step)
    n = max(1, min(n_min, limit))
    while n <= limit:
        if _max_weight_step(n) * offset_cm <= bound + 1e-12:
            return n
        n += 1
    return None


def lock_feet(skeleton: Skeleton, rotations: np.ndarray, root_positions: np.ndarray, fps: float,
              t0: int, t1: int, ground_cm: float, *, leg_list=None, clearance: np.ndarray | None = None,
              blend_s: float = BLEND_S, max_blend_speed_cm_s: float = MAX_BLEND_SPEED_CM_S,
              contact_kwargs: dict | None = None, slack: float = SLACK,
              return_info: bool = False):
    """New local rotations [F, J, 3, 3] of the span with the feet locked (root positions are
    never changed, so they are not returned).

    rotations [F, J, 3, 3] and root_positions [F, 3] (file units) are the whole span: A's frames
    [0, t0), the transition [t0, t1), B's frames [t1, F); A's and B's frames are returned bit for
    bit. `ground_cm` is the floor (e.g. :func:`lsopa_cli.finishing.contacts.ground_level` of the
    clips): no ankle or toe point of the transition goes under it, or under the lower of that
    point's heights on A's last and B's first frame when those are already lower (a transition
    that lifted such a foot would jump at the seam).

    Contacts are detected on A's part alone, on B's part alone and, for inner locks, on the whole
    span (so the decoded frames are judged with their context); `contact_kwargs` passes threshold
    overrides to :func:`lsopa_cli.finishing.contacts.detect_point_contacts`, `clearance`
    [n_legs, 2] the points' planted heights (estimated from A's and B's frames when None).

    With `return_info`, returns (rotations, info) with the legs, the locks and the contacts.
    A skeleton without legs, or an empty transition, comes back unchanged.
    """
    rotations = np.asarray(rotations, dtype=float)
    root_positions = np.asarray(root_positions, dtype=float)
    out = rotations.copy()
    n_frames = rotations.shape[0]
    t0, t1 = int(max(0, t0)), int(min(n_frames, t1))
    leg_list = find_legs(skeleton) if leg_list is None else list(leg_list)
    info = {"legs": leg_list, "locks": [], "contacts_a": None, "contacts_b": None, "contacts_t": None}
    if not leg_list or t1 <= t0:
        return (out, info) if return_info else out
    params = replace(CONTACT, **(contact_kwargs or {})) if contact_kwargs else CONTACT
    unit = skeleton.unit_cm

    g_rot, g_pos = global_transforms(skeleton, rotations, root_positions)
    pts = foot_points(skeleton, g_rot, g_pos, leg_list) * unit          # [F, L, 2, 3] cm
    hips = g_pos[:, [leg.hip for leg in leg_list]] * unit               # [F, L, 3]
    has_toe = np.array([leg.toe is not None or leg.ankle in skeleton.end_sites for leg in leg_list])

    real = np.zeros(n_frames, dtype=bool)
    real[:t0] = True
    real[t1:] = True
    if clearance is None:
        clearance = planted_clearance(pts[real] if real.any() else pts, ground_cm)
    clearance = np.asarray(clearance, dtype=float)
    contacts_a = detect_point_contacts(pts[:t0], ground_cm, fps, clearance=clearance, params=params) if t0 > 0 else None
    contacts_b = detect_point_contacts(pts[t1:], ground_cm, fps, clearance=clearance, params=params) if t1 < n_frames else None
    contacts_t = detect_point_contacts(pts, ground_cm, fps, clearance=clearance, params=params)
    for c in (contacts_a, contacts_b, contacts_t):
        if c is not None:
            c[:, ~has_toe, 1] = False
    h = pts[..., 1] - ground_cm - clearance[None]
    on, off = CONTACT.height_on_cm, CONTACT.height_off_cm
    always = np.ones_like(h, dtype=bool)
    low = _hysteresis(h < on, h < off, always, always)                   # height only
    info.update(contacts_a=contacts_a, contacts_b=contacts_b, contacts_t=contacts_t[t0:t1])

    bound = max_blend_speed_cm_s / fps
    n_min = max(2, int(round(blend_s * fps)))
    n_step = int(round(STEP_SWING_S * fps))
    min_lock = max(1, int(round(CONTACT.min_contact_s * fps)))

    floor = np.full((len(leg_list), 2), float(ground_cm))
    for k in ([t0 - 1] if t0 > 0 else []) + ([t1] if t1 < n_frames else []):
        floor = np.minimum(floor, pts[k, :, :, 1])

    plants_a, plants_b = _edge_plants(contacts_a, fps, True), _edge_plants(contacts_b, fps, False)
    point_a = None if plants_a is None else [_plant_point(plants_a[li], h[t0 - 1, li]) for li in range(len(leg_list))]
    point_b = None if plants_b is None else [_plant_point(plants_b[li], h[t1, li]) for li in range(len(leg_list))]
    windows = _step_windows(plants_a, plants_b, point_a, low, pts, t0, t1, fps)

    for li, leg in enumerate(leg_list):
        reach = (np.linalg.norm(skeleton.offsets[leg.knee]) + np.linalg.norm(skeleton.offsets[leg.ankle])) \
            * unit * (1.0 - max(REACH_MARGIN, slack))
        rel = pts[:, li] - pts[:, li, :1]                                # [F, 2, 3] point - ankle

        def reachable(point, position, frames):
            target = position - rel[frames, point]
            return np.linalg.norm(target - hips[frames, li], axis=-1) <= reach

        def offset(lock, k):
            """Ankle correction (cm) that puts the lock's point on its lock position on frame k,
            except that a decoded foot higher than the lock keeps its height: a lock stops the
            foot sliding or sinking, not lifting (so a foot lifts when the decoded one does, and
            lands when it does). On a real frame next to A's or B's lock this is 0."""
            d = lock.position_at(k) - pts[k, li, lock.point]
            d[1] = max(d[1], 0.0)
            return d

        locks: list[Lock] = []
        lock_a = lock_b = None
        if plants_a is not None and plants_a[li].any():
            p = point_a[li]
            pos = pts[t0 - 1, li, p]
            e = t0
            while e < t1 and low[e, li, p] and reachable(p, pos, np.array([e]))[0]:
                e += 1
            lock_a = Lock(li, p, t0, e, np.repeat(pos[None], max(e - t0, 1), axis=0), "a")
        if plants_b is not None and plants_b[li].any():
            p = point_b[li]
            pos = pts[t1, li, p]
            s = t1
            while s > t0 and low[s - 1, li, p] and reachable(p, pos, np.array([s - 1]))[0]:
                s -= 1
            lock_b = Lock(li, p, s, t1, np.repeat(pos[None], max(t1 - s, 1), axis=0), "b")

        if lock_a is not None and lock_b is not None and lock_a.end >= lock_b.start:
            # The decoded foot never lifts between A's plant and B's: one lock from A's position
            # to B's (of A's point, which on B's first frame is where B has it). Plants more
            # than STEP_CM apart are joined by a step (_step): the foot stays, lifts, swings and
            # lands while the other feet are down (_step_windows).
            # Closer plants are joined by a slide that advances in step with the decoded foot's
            # own horizontal path (a shuffle stays a shuffle) and never faster.
            p = lock_a.point
            pa, pb = pts[t0 - 1, li, p], pts[t1, li, p]
            dist = float(np.linalg.norm((pb - pa)[[0, 2]]))
            if li in windows:
                pos = _step(pa, pb, t0, t1, *windows[li])
            else:
                steps = np.linalg.norm(np.diff(pts[t0 - 1:t1 + 1, li, p][:, [0, 2]], axis=0), axis=1)
                travelled = np.cumsum(steps)[:-1]                        # frames t0 .. t1-1
                if steps.sum() > 1e-9:
                    alpha = travelled / steps.sum()
                else:
                    alpha = smoothstep(np.arange(1, t1 - t0 + 1) / (t1 - t0 + 1))
                pos = pa[None] + alpha[:, None] * (pb - pa)[None]
            lock = Lock(li, p, t0, t1, pos, "ab", info={"slide_cm": dist})
            locks.append(lock)
        else:
            if lock_a is not None:
                locks.append(lock_a)
            if lock_b is not None:
                locks.append(lock_b)
            # Inner locks: contacts of the decoded frames not already held by A's or B's lock.
            taken = np.zeros(n_frames, dtype=bool)
            for lk in locks:
                taken[lk.start:lk.end] = True
            leg_contact = contacts_t[:, li].any(axis=1)
            for s, e in _runs(leg_contact):
                s, e = max(int(s), t0), min(int(e), t1)
                if e - s < min_lock or taken[s:e].any():
                    continue
                p = 1 if has_toe[li] and contacts_t[s:e, li, 1].sum() >= contacts_t[s:e, li, 0].sum() else 0
                # Held where it is on average along the ground, at the height it is planted at
                # (its lowest: a contact's first and last frames are still coming down or
                # already lifting).
                pos = pts[s:e, li, p].mean(axis=0)
                pos[1] = pts[s:e, li, p, 1].min()
                ok = reachable(p, pos, np.arange(s, e))
                best = max(((int(a), int(b)) for a, b in _runs(ok)), key=lambda r: r[1] - r[0], default=None)
                if best is None or best[1] - best[0] < min_lock:
                    continue
                a, b = s + best[0], s + best[1]
                locks.append(Lock(li, p, a, b, np.repeat(pos[None], b - a, axis=0), "inner"))
            locks.sort(key=lambda lk: lk.start)
            locks = _fit_ends(locks, offset, t0, t1, n_min, bound, min_lock, n_step)

        # Combine. Inside a lock the correction holds the point on its position. In every gap
        # (between two locks, or between a lock and the transition's start or end, where the
        # real frame needs no correction) the corrections at the gap's two edges are faded: the
        # free foot keeps its own motion (lifting, swinging) plus an offset that goes to zero,
        # or, in a gap too short for both ramps, turns from one edge's offset into the other's.
        correction = np.zeros((n_frames, 3))
        for lk in locks:
            for k in range(lk.start, lk.end):
                correction[k] = offset(lk, k)
        zero = np.zeros(3)
        bounds = [(t0, zero, None)] + [(lk.end, offset(lk, lk.end - 1), lk) for lk in locks]
        nexts = [(lk.start, offset(lk, lk.start), lk) for lk in locks] + [(t1, zero, None)]
        for (g0, d_left, lk_left), (g1, d_right, lk_right) in zip(bounds, nexts):
            n_out, n_in = _fill_gap(correction, g0, g1, d_left, d_right, n_min, bound, n_step)
            if lk_left is not None:
                lk_left.n_out = n_out
            if lk_right is not None:
                lk_right.n_in = n_in
        correction[:t0] = 0.0
        correction[t1:] = 0.0
        target = pts[:, li, 0] + correction

        # The ground: raise the ankle target until no foot point is under the floor (the foot
        # keeps its decoded orientation, so each point's height relative to the ankle is known).
        # Between two locks whose spots lie over STEP_CM apart the foot is stepping: it clears
        # the ground by a lift on a half sine, so it swings instead of skimming the floor.
        clear = np.zeros(n_frames)
        for left, right in zip(locks, locks[1:]):
            apart = np.linalg.norm((right.position_at(right.start) - left.position_at(left.end - 1))[[0, 2]])
            if apart > STEP_CM and right.start - left.end >= 2:
                u = (np.arange(left.end, right.start) + 1.0 - left.end) / (right.start - left.end + 1)
                clear[left.end:right.start] = _lift(apart) * np.sin(np.pi * u)
        # A ramp that carries a free foot more than STEP_CM into its lock (or out of it) is a
        # step too: the foot lifts on the way instead of gliding over the floor to its spot.
        for lk in locks:
            for n, edge, frames in ((lk.n_in, lk.start, np.arange(lk.start - lk.n_in, lk.start)),
                                    (lk.n_out, lk.end - 1, np.arange(lk.end, lk.end + lk.n_out))):
                frames = frames[(frames >= t0) & (frames < t1)]
                if n < 2 or len(frames) < 2:
                    continue
                slide = float(np.linalg.norm(offset(lk, edge)[[0, 2]]))
                if slide > STEP_CM:
                    u = (frames - frames[0] + 1.0) / (len(frames) + 1)
                    clear[frames] = np.maximum(clear[frames], _lift(slide) * np.sin(np.pi * u))
        clear = np.maximum(clear, _skim_lift(target, rel, floor[li], locks, t0, t1, fps))
        needed = np.max(floor[li][None] + clear[:, None] - rel[:, :, 1], axis=1)   # [F] lowest ankle height
        target[:, 1] = np.maximum(target[:, 1], needed)
        change = np.linalg.norm(target - pts[:, li, 0], axis=1) > 1e-9
        change[:t0] = False
        change[t1:] = False
        if change.any():
            out = solve_leg(skeleton, out, root_positions, leg, target / unit, change, slack=slack, soft=SOFT_REACH)
        out = _steady_feet(skeleton, out, root_positions, leg, locks, fps)
        info["locks"].extend(locks)
    return (out, info) if return_info else out


SKIM_CM = 4.0      # a free foot moving over the floor is lifted to at least this above it
SKIM_SPEED_CM_S = 20.0   # ... when its points move faster than this (a contact's speed limit)
SKIM_RISE_S = 0.15       # ... rising (and coming down) smoothly over this


def _skim_lift(target, rel, floor, locks, t0: int, t1: int, fps: float) -> np.ndarray:
    """[F] clearance (cm) for a free foot that would glide over the floor: outside its locks,
    where one of its points is under SKIM_CM above the floor and the foot moves faster than a
    planted one may, it is lifted to SKIM_CM (a shuffle on the spot becomes a small step). The
    lift rises before the glide and falls after it, each smoothly over SKIM_RISE_S."""
    n = len(target)
    free = np.zeros(n, dtype=bool)
    free[t0:t1] = True
    for lk in locks:
        free[max(lk.start - lk.n_in, 0): lk.end + lk.n_out] = False
    points = target[:, None, :] + rel                                    # [F, 2, 3] cm
    speed = np.zeros(n)
    speed[1:] = np.linalg.norm(np.diff(points[..., [0, 2]], axis=0), axis=2).max(axis=1) * fps
    low = (points[..., 1] - floor[None]).min(axis=1) < SKIM_CM
    skim = free & low & (speed > SKIM_SPEED_CM_S)
    if not skim.any():
        return np.zeros(n)
    # Full lift on every gliding frame, however short the glide; off it, the lift fades with the
    # distance (frames) to the nearest gliding frame along a smoothstep, so the foot starts and
    # stops rising gently (a sudden start jerks the knee of a straight leg).
    rise = max(1.0, SKIM_RISE_S * fps)
    lift = SKIM_CM * smoothstep(np.clip(1.0 - distance_transform_edt(~skim) / rise, 0.0, 1.0))
    lift[:t0] = 0.0
    lift[t1:] = 0.0
    return lift


STEADY_S = 0.25   # window of the moving average that steadies a held foot's orientation
STEADY_FADE_S = 0.05   # ... which fades in and out over this at the lock's ends


def _steady_feet(skeleton: Skeleton, rotations: np.ndarray, root_positions: np.ndarray, leg, locks,
                 fps: float) -> np.ndarray:
    """A foot held by its ankle also keeps steady in orientation: over each ankle lock its global
    rotation is a moving average (STEADY_S) of the decoded one, so jitter in the clips (toes
    that twitch while the foot stands) does not sweep the toes over the floor, while the foot's
    slow rolling is kept. The average fades back to the decoded rotation at the lock's two ends
    (over STEADY_FADE_S),
    so nothing jumps, and the ankle point does not move."""
    window = max(3, int(round(STEADY_S * fps)))
    for lk in locks:
        if lk.point != 0 or lk.end - lk.start < 3:
            continue
        frames = np.arange(lk.start, lk.end)
        g_rot, _ = global_transforms(skeleton, rotations[frames], root_positions[frames])
        decoded = Rotation.from_matrix(g_rot[:, leg.ankle])
        q = decoded.as_quat()
        q *= np.sign(np.sum(q * q[:1], axis=1, keepdims=True) + 1e-300)     # one hemisphere
        steady = Rotation.from_quat(uniform_filter1d(q, min(window, len(q)), axis=0, mode="nearest"))
        edge = np.minimum(frames - lk.start, lk.end - 1 - frames) / max(1.0, STEADY_FADE_S * fps)
        toward = (decoded.inv() * steady).as_rotvec() * smoothstep(edge)[:, None]
        mask = np.zeros(len(rotations), dtype=bool)
        mask[frames] = True
        full = np.broadcast_to(np.eye(3), (len(rotations), 3, 3)).copy()
        full[frames] = (decoded * Rotation.from_rotvec(toward)).as_matrix()
        rotations = set_global_rotation(skeleton, rotations, leg.ankle, full, mask)
    return rotations


def _fill_gap(correction: np.ndarray, g0: int, g1: int, d_left: np.ndarray, d_right: np.ndarray,
              n_min: int, bound: float, n_step: int = 0) -> tuple[int, int]:
    """Fill correction[g0:g1] between the offset `d_left` (on frame g0 - 1) and `d_right` (on
    frame g1): a ramp out of the one and a ramp into the other with nothing in between when both
    fit, else one crossfade over the whole gap. Returns the (out, in) ramp lengths."""
    gap = g1 - g0
    if gap <= 0:
        return 0, 0
    n_out = _ramp_length(float(np.linalg.norm(d_left)), n_min, gap, bound, n_step)
    n_in = _ramp_length(float(np.linalg.norm(d_right)), n_min, gap, bound, n_step)
    if n_out is not None and n_in is not None and n_out + n_in <= gap:
        if n_out:
            correction[g0:g0 + n_out] = _ramp_weights(n_out, False)[:, None] * d_left[None]
        if n_in:
            correction[g1 - n_in:g1] = _ramp_weights(n_in, True)[:, None] * d_right[None]
        return n_out, n_in
    x = smoothstep(np.arange(1, gap + 1) / (gap + 1))
    correction[g0:g1] = d_left[None] + x[:, None] * (d_right - d_left)[None]
    return gap, gap


def _fit_ends(locks: list[Lock], offset, t0: int, t1: int, n_min: int, bound: float,
              min_lock: int, n_step: int = 0) -> list[Lock]:
    """Shorten the first and last lock until their ramps fit inside the transition.

    Next to A's frames (before the first lock) and B's (after the last) the correction must be
    back to zero, since the real frame there is not corrected. A lock is shortened until its
    ramp fits: the offset to fade is then smaller (the decoded foot has slid less). A's lock
    keeps its start at t0 and B's its end at t1, which need no ramp (the real frame next to them
    is already at the lock); shortened to nothing they have no offset left and the foot moves as
    decoded. An inner lock that cannot keep `min_lock` frames is dropped. Gaps between two locks
    are not shortened for: their ramps share the gap (see _fill_gap).
    """
    locks = list(locks)
    while locks and locks[0].kind not in ("a", "ab"):
        lk = locks[0]
        last = lk.end if lk.kind == "b" else lk.end - min_lock
        s = lk.start
        while s <= last and _ramp_length(float(np.linalg.norm(offset(lk, s))), n_min, s - t0, bound, n_step) is None:
            s += 1
        if s > last:
            locks.pop(0)
            continue
        lk.position = lk.position[min(s - lk.start, len(lk.position) - 1):]
        lk.start = s
        break
    while locks and locks[-1].kind not in ("b", "ab"):
        lk = locks[-1]
        first = lk.start if lk.kind == "a" else lk.start + min_lock
        e = lk.end
        while e >= first and _ramp_length(float(np.linalg.norm(offset(lk, e - 1))), n_min, t1 - e, bound, n_step) is None:
            e -= 1
        if e < first:
            locks.pop()
            continue
        lk.position = lk.position[:max(e - lk.start, 1)]
        lk.end = e
        break
    # Gaps between two locks: shorten the lock with the larger offset at the gap, a frame at a
    # time, until the gap's ramps or crossfade keep within the bound (or neither can shorten).
    for left, right in zip(locks[:-1], locks[1:]):
        while True:
            d_left, d_right = offset(left, left.end - 1), offset(right, right.start)
            if _gap_ok(right.start - left.end, d_left, d_right, n_min, bound, n_step):
                break
            can_left = (left.kind == "a" and left.end > t0) or \
                (left.kind == "inner" and left.end - left.start > min_lock)
            can_right = (right.kind == "b" and right.start < t1) or \
                (right.kind == "inner" and right.end - right.start > min_lock)
            if not (can_left or can_right):
                break
            if can_left and (not can_right or np.linalg.norm(d_left) >= np.linalg.norm(d_right)):
                left.end -= 1
                left.position = left.position[:max(left.end - left.start, 1)]
            else:
                right.start += 1
                right.position = right.position[1:] if len(right.position) > 1 else right.position
    return locks


def _gap_ok(gap: int, d_left: np.ndarray, d_right: np.ndarray, n_min: int, bound: float,
            n_step: int = 0) -> bool:
    """Can _fill_gap bridge these offsets over `gap` frames within the speed bound?"""
    if gap <= 0:
        return bool(np.linalg.norm(d_right - d_left) <= bound)
    n_out = _ramp_length(float(np.linalg.norm(d_left)), n_min, gap, bound, n_step)
    n_in = _ramp_length(float(np.linalg.norm(d_right)), n_min, gap, bound, n_step)
    if n_out is not None and n_in is not None and n_out + n_in <= gap:
        return True
    return _max_weight_step(gap) * float(np.linalg.norm(d_right - d_left)) <= bound + 1e-12
