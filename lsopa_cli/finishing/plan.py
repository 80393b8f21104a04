"""Step 2 of the feet: a plan per foot, as a person would move it.

Each foot's transition frames ``[t0, t1)`` are cut into phases:

* ``plant``: the foot is held on the ground by one point (its position may slide a few cm when
  A's and B's spots are that close);
* ``swing``: a step from the plant before to the plant after, lifting and landing;
* ``free``: the method's own foot motion (a foot in the air at a seam, a kick), with the
  corrections of the plants next to it fading in and out.

The rules, per foot, from its contacts (:mod:`.contacts`):

* planted at both seams: one plant (spots within ``step_min_cm``), or steps of at most
  ``max_step_legs`` leg lengths from A's spot to B's, with plants between; when those steps
  would hold a spot beyond the leg's reach for longer than ``swing_min_s`` (the body went
  elsewhere), planned as a foot planted at one seam is, from both seams;
* planted at A's seam only: A's plant holds while the method's foot stays low and the leg can
  reach it, and is let go in time for the correction to fade before B; then free;
* planted at B's seam only: the same, backward: free, then landed on B's spot in time;
* in between, the method's own contacts are plants, and two plants further apart than
  ``step_min_cm`` are joined by a swing.

The legs take turns: the steps of feet planted at both seams are laid out one after another,
their counts differing by one at most (the foot with more steps first and last, as a walk
starts and stops; on equal counts in the order whose paths pass furthest from the standing
foot, the trailing foot first on a tie), in the longest stretch where every other foot is
down, each lasting what a step of its length takes (at the clips' own pace when they step
faster, :attr:`.contacts.SpanContacts.step_speed_cm_s`) and timed by the body: its swing is
centred where the root passes the middle of the step, so a foot is not left far behind a body
that has moved on.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..motion_ops import smoothstep
from ..body import _runs
from .contacts import Plant, SpanContacts, ankles_apart_cm
from .params import DEFAULT, FinishingParams


@dataclass
class Phase:
    kind: str                 # "plant", "swing" or "free"
    start: int                # span frames [start, end)
    end: int
    point: int = 0            # plant: the held point (0 ankle, 1 toe point)
    positions: np.ndarray | None = None   # plant: [end - start, 3] cm where the point is held
    length_cm: float = 0.0    # swing: the step's horizontal length
    info: dict = field(default_factory=dict)   # {"slide": True}: a plant sliding between two others;
    #                                            {"stand": True}: a step's spot on the way, stood on flat


def fade_frames(offset_cm: float, fps: float, params: FinishingParams = DEFAULT) -> int:
    """Frames a smoothstep needs to fade an offset away adding at most blend_speed_cm_s to the
    foot (a smoothstep's steepest slope is 1.5 x its mean)."""
    return int(np.ceil(max(params.blend_min_s * fps, 1.5 * offset_cm * fps / params.blend_speed_cm_s)))


def _held(plant: Plant, start: int, end: int) -> Phase:
    return Phase("plant", start, end, plant.point, np.repeat(plant.position[None], max(end - start, 0), axis=0))


def _reaches(c: SpanContacts, li: int, plant: Plant, k: int) -> bool:
    """Can the leg hold the plant on frame k (the held point where the plant is, the foot at the
    orientation it has on the plant's own frame, as the targets hold it)?"""
    ankle = plant.position - (c.foot_rot[plant.start, li] @ c.toe_cm[li] if plant.point == 1 else 0.0)
    return bool(np.linalg.norm(ankle - c.hips_cm[k, li]) <= c.leg_cm[li] * (1 - 1e-4))


def _release(c: SpanContacts, li: int, plant: Plant, t0: int, t1: int, fps: float, params, forward: bool) -> int:
    """A's plant (forward) is held from t0 up to the returned frame; B's plant (backward) from
    the returned frame to t1. Held while the method's foot is low and the leg reaches, and let
    go early enough for the correction to fade before the far seam."""
    p = plant.point
    frames = range(t0, t1) if forward else range(t1 - 1, t0 - 1, -1)
    edge = t0 if forward else t1
    for k in frames:
        if not (c.low[k, li, p] and _reaches(c, li, plant, k)):
            break
        edge = k + 1 if forward else k
    while True:
        k = edge - 1 if forward else edge
        if (edge == t0) if forward else (edge == t1):
            return edge
        offset = float(np.linalg.norm(plant.position - c.points_cm[k, li, p]))
        room = (t1 - edge) if forward else (edge - t0)
        if fade_frames(offset, fps, params) <= room:
            return edge
        edge += -1 if forward else 1


def _fades(c: SpanContacts, li: int, plant: Plant, free_from: int | None, free_to: int | None,
           fps: float, params) -> bool:
    """Does a contact of the method's own leave room for its correction to fade in from a free
    stretch starting at `free_from` (None: a plant comes before it) and out to one ending at
    `free_to` (None: a plant follows)? One too near a seam would be caught in a jump."""
    def offset(k):
        return float(np.linalg.norm(plant.position - c.points_cm[k, li, plant.point]))
    if free_from is not None and plant.start - free_from < fade_frames(offset(plant.start), fps, params):
        return False
    if free_to is not None and free_to - plant.end < fade_frames(offset(plant.end - 1), fps, params):
        return False
    return True


def _offset(c: SpanContacts, li: int, plant: Plant, k: int) -> float:
    """How far (cm) the plant's point is from where the method has it on frame k."""
    return float(np.linalg.norm(plant.position - c.points_cm[k, li, plant.point]))


def _join(plants: list[Plant], c: SpanContacts, li: int, t0: int, t1: int, fps: float, params) -> list[Phase]:
    """Phases covering [t0, t1) from time-ordered plants (each clipped to the transition): free
    before the first and after the last (unless they reach a seam), and between two plants a
    swing when their spots lie over step_min_cm apart, else free (the fade carries the foot)."""
    phases: list[Phase] = []
    cursor = t0
    previous = None
    for plant in plants:
        s, e = max(plant.start, t0), min(plant.end, t1)
        if e <= s or s < cursor:
            continue
        if s > cursor:
            if previous is None:
                phases.append(Phase("free", cursor, s))
            else:
                length = float(np.linalg.norm((plant.position - previous.position)[[0, 2]]))
                if length > params.step_min_cm and s - cursor >= 2:
                    phases.append(Phase("swing", cursor, s, length_cm=length))
                elif plant.point != previous.point:
                    # Held by different points (heel, then ball): the foot goes free between
                    # them, for as long as the two corrections take to fade, the earlier plant
                    # giving up frames when they are closer in time (else the foot jumps).
                    need = max(fade_frames(_offset(c, li, previous, cursor - 1), fps, params),
                               fade_frames(_offset(c, li, plant, s), fps, params))
                    start = max(phases[-1].start + 1, s - need)
                    if start < cursor:
                        phases[-1].end = start
                        phases[-1].positions = phases[-1].positions[:start - phases[-1].start]
                        cursor = start
                    phases.append(Phase("free", cursor, s))
                else:
                    # Two plants this close are one: the foot slides the few cm between them
                    # rather than being let go and caught again in a handful of frames.
                    u = smoothstep((np.arange(cursor, s) - (cursor - 1)) / (s - cursor + 1))[:, None]
                    spot = previous.position + u * (plant.position - previous.position)
                    phases.append(Phase("plant", cursor, s, previous.point, spot, info={"slide": True}))
        phases.append(_held(plant, s, e))
        cursor, previous = e, plant
    if cursor < t1:
        phases.append(Phase("free", cursor, t1))
    return phases


def _stepper_phases(c: SpanContacts, li: int, swings: list[tuple[int, int]], t0: int, t1: int) -> list[Phase]:
    """Phases of a foot planted at both seams that steps: A's plant, then per swing (start, end)
    a swing and a plant on the way (the last one B's), the spots evenly spaced on the line, the
    ankle standing at its planted height."""
    a, b = c.a_plant[li], c.b_plant[li]
    ankle_a, ankle_b = c.points_cm[t0 - 1, li, 0], c.points_cm[t1, li, 0]
    phases = [_held(a, t0, swings[0][0])]
    n = len(swings)
    length = float(np.linalg.norm((ankle_b - ankle_a)[[0, 2]])) / n
    for j, (s, e) in enumerate(swings):
        phases.append(Phase("swing", s, e, length_cm=length))
        end = swings[j + 1][0] if j + 1 < n else t1
        if j + 1 < n:
            # On the line across the floor, at the height the ankle has when it stands (between
            # a heel raised at A and a flat foot at B, the mean height would hover).
            spot = Plant(0, ankle_a + (j + 1) / n * (ankle_b - ankle_a), e, end)
            spot.position[1] = c.planted_cm[li, 0]
        else:
            spot = Plant(b.point, b.position, e, end)
        phases.append(_held(spot, e, end))
        if j + 1 < n:
            phases[-1].info["stand"] = True     # the targets stand the foot flat on it
    return [ph for ph in phases if ph.end > ph.start]


def plan_feet(c: SpanContacts, root_cm: np.ndarray, t0: int, t1: int, fps: float,
              params: FinishingParams = DEFAULT) -> list[list[Phase]]:
    """Per leg, the phases covering [t0, t1) (see the module docstring). `root_cm` [F, 3] is the
    span's root path, whose direction tells which foot trails."""
    n_legs = len(c.legs)
    plans: list[list[Phase] | None] = [None] * n_legs
    steps: dict[int, int] = {}          # leg -> number of steps
    for li in range(n_legs):
        a, b = c.a_plant[li], c.b_plant[li]
        if a is not None and b is not None:
            ankle_a, ankle_b = c.points_cm[t0 - 1, li, 0], c.points_cm[t1, li, 0]
            d = float(np.linalg.norm((ankle_b - ankle_a)[[0, 2]]))
            if d <= params.step_min_cm:
                u = smoothstep((np.arange(t0, t1) - (t0 - 1)) / (t1 - t0 + 1))[:, None]
                end = c.points_cm[t1, li, a.point]
                plans[li] = [Phase("plant", t0, t1, a.point, a.position + u * (end - a.position))]
            else:
                steps[li] = int(np.ceil(d / (params.max_step_legs * c.leg_cm[li])))
            continue
        plans[li] = _own_steps(c, li, t0, t1, fps, params)
    if steps:
        _schedule(c, plans, steps, root_cm, t0, t1, fps, params)
        for li in steps:
            # The steps are timed by where the root passes over them; a body that goes
            # elsewhere (a long transition's own motion) leaves the leg holding a spot out of
            # its reach, stretched: a lunge neither clip has. Then the foot steps as the
            # method's does.
            if _out_of_reach_frames(c, li, plans[li]) > params.swing_min_s * fps:
                plans[li] = _own_steps(c, li, t0, t1, fps, params)
    if n_legs == 2:
        _make_room(c, plans, t0, t1, params)
    _give_steps_time(plans, fps, params, c.step_speed_cm_s)
    return plans


def _own_steps(c: SpanContacts, li: int, t0: int, t1: int, fps: float, params) -> list[Phase]:
    """A foot's phases from its seam plants and the method's own contacts: A's plant held from t0
    and B's up to t1 as far as :func:`_release` allows, the method's contacts in between where
    their corrections can fade, joined by :func:`_join`."""
    a, b = c.a_plant[li], c.b_plant[li]
    plants: list[Plant] = []
    if a is not None:
        plants.append(Plant(a.point, a.position, t0, _release(c, li, a, t0, t1, fps, params, True)))
    landing = None
    if b is not None:
        landing = Plant(b.point, b.position, _release(c, li, b, t0, t1, fps, params, False), t1)
    lo = plants[0].end if plants else t0
    hi = landing.start if landing is not None else t1
    plants += [p for p in c.inner[li] if p.start >= lo + 1 and p.end <= hi - 1
               and _fades(c, li, p, lo if not plants else None, hi if landing is None else None, fps, params)]
    if landing is not None:
        plants.append(landing)
    return _join(plants, c, li, t0, t1, fps, params)


def _out_of_reach_frames(c: SpanContacts, li: int, phases: list[Phase]) -> int:
    """The longest run of frames on which a plant of the phases holds its point where the leg
    cannot reach (:func:`_reaches`)."""
    run = best = 0
    for ph in phases:
        if ph.kind != "plant":
            run = 0
            continue
        for k in range(ph.start, ph.end):
            run = run + 1 if not _reaches(c, li, Plant(ph.point, ph.positions[k - ph.start], ph.start, ph.end), k) else 0
            best = max(best, run)
    return best


def _give_steps_time(plans: list[list[Phase]], fps: float, params, speed: float | None = None) -> None:
    """A swing between two plants squeezed into fewer frames than a step of its length takes
    (the method's foot stood until late, then planted far off) starts earlier, taking frames
    from the plant before it where every other foot is planted: the legs still take turns.
    What it still lacks it takes from the plant after it, landing later on the same spot (the
    plant keeps one frame), over frames where no other foot is swinging, and then from the
    plant before it over such frames too (the other foot moving as the method has it, off the
    ground or not): a foot set down a moment late, or lifted while the other one is light, is
    hardly seen; one flung across the floor faster than any foot in the clips is."""
    t1 = max(ph.end for phases in plans for ph in phases)
    planted = np.ones((len(plans), t1), dtype=bool)
    swinging = np.zeros((len(plans), t1), dtype=bool)
    for li, phases in enumerate(plans):
        for ph in phases:
            planted[li, ph.start:ph.end] = ph.kind == "plant"
            swinging[li, ph.start:ph.end] = ph.kind == "swing"
    for li, phases in enumerate(plans):
        others_planted = np.delete(planted, li, axis=0).all(axis=0)
        others_still = ~np.delete(swinging, li, axis=0).any(axis=0)
        for j in range(1, len(phases)):
            swing, held = phases[j], phases[j - 1]
            if swing.kind != "swing" or held.kind != "plant" or held.info.get("slide"):
                continue
            short = params.swing_frames(swing.length_cm, fps, speed) - (swing.end - swing.start)
            landing = phases[j + 1] if j + 1 < len(phases) else None
            if landing is not None and (landing.kind != "plant" or landing.info.get("slide")):
                landing = None
            short = _start_earlier(swing, held, others_planted, short)
            if landing is not None:
                short = _land_later(swing, landing, others_still, short)
            _start_earlier(swing, held, others_still, short)


def _start_earlier(swing: Phase, held: Phase, allowed: np.ndarray, short: int) -> int:
    """Move the swing's start back into the plant before it over `allowed` frames (the plant
    keeps one frame), by `short` frames at most; returns what is still short."""
    start = swing.start
    while short > 0 and start - 1 > held.start and allowed[start - 1]:
        start -= 1
        short -= 1
    if start < swing.start:
        held.end = start
        held.positions = held.positions[:start - held.start]
        swing.start = start
    return short


def _land_later(swing: Phase, landing: Phase, allowed: np.ndarray, short: int) -> int:
    """Move the swing's end on into the plant after it over `allowed` frames (the plant keeps
    one frame), by `short` frames at most; returns what is still short."""
    end = swing.end
    while short > 0 and end + 1 < landing.end and allowed[end]:
        end += 1
        short -= 1
    if end > swing.end:
        landing.positions = landing.positions[end - landing.start:]
        landing.start = end
        swing.end = end
    return short


def _make_room(c: SpanContacts, plans: list[list[Phase]], t0: int, t1: int, params) -> None:
    """A foot does not land where the other stands: when one foot's A plant is held (before it
    goes free) until the other foot sets down within legs_apart x the clips' closest ankle
    approach of it, the standing foot lets go as the other starts the move that lands it, and
    makes way (the targets' keep-apart) while it comes."""
    least = ankles_apart_cm(c, t0, t1, params)
    for li, lj in ((0, 1), (1, 0)):
        first = plans[li][0]
        if first.kind != "plant" or first.start != t0 or len(plans[li]) < 2 or plans[li][1].kind != "free":
            continue
        standing = c.points_cm[t0 - 1, li, 0]
        for k, ph in enumerate(plans[lj]):
            if k == 0 or ph.kind != "plant" or not t0 < ph.start <= first.end:
                continue
            ankle = ph.positions[0] - (c.foot_rot[ph.start, lj] @ c.toe_cm[lj] if ph.point == 1 else 0.0)
            if np.linalg.norm((ankle - standing)[[0, 2]]) < least:
                release = max(plans[lj][k - 1].start, t0 + 1)
                plans[li][:2] = [Phase("plant", t0, release, first.point, first.positions[:release - t0]),
                                 Phase("free", release, plans[li][1].end)]
                break


def _point_segment(p, a, b) -> float:
    """Horizontal distance from point p to the segment a-b ([3] each; XZ only)."""
    p, a, b = p[[0, 2]], a[[0, 2]], b[[0, 2]]
    ab = b - a
    u = float(np.clip((p - a) @ ab / max(float(ab @ ab), 1e-12), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + u * ab)))


def _step_order(c, steps: dict, root_cm, t0: int, t1: int, params) -> list[int]:
    """Which foot steps first. With two feet to step, the order whose first steps pass furthest
    from the standing foot (the first foot's path from the second's spot, then the second's path
    from where the first landed): a foot never swings through the other. Between orders equally
    clear (within step_min_cm), the trailing foot first, as in a walk."""
    legs_ = list(steps)
    ankle_a = {li: c.points_cm[t0 - 1, li, 0] for li in legs_}
    first = {li: ankle_a[li] + (c.points_cm[t1, li, 0] - ankle_a[li]) / steps[li] for li in legs_}
    travel = (root_cm[t1] - root_cm[t0 - 1])[[0, 2]]

    def trailing(li):
        if np.linalg.norm(travel) > params.step_min_cm:
            return float(ankle_a[li][[0, 2]] @ travel)
        return -float(np.linalg.norm((first[li] - ankle_a[li])[[0, 2]]))
    order = sorted(legs_, key=trailing)
    if len(order) == 2:
        i, j = order
        clear = lambda x, y: min(_point_segment(ankle_a[y], ankle_a[x], first[x]),  # noqa: E731
                                 _point_segment(first[x], ankle_a[y], first[y]))
        if clear(j, i) > clear(i, j) + params.step_min_cm:
            order = [j, i]
    return order


def _passes(root_cm, a, b, lo: int, hi: int, fallback: float) -> float:
    """The frame in [lo, hi) where the root, projected on the step a -> b, passes the step's
    middle; `fallback` when it never does there."""
    ab = (b - a)[[0, 2]]
    length = float(np.linalg.norm(ab))
    if length < 1e-6:
        return fallback
    progress = ((root_cm[lo:hi] - a)[:, [0, 2]] @ ab) / (length * length)
    past = np.flatnonzero(progress >= 0.5)
    if len(past) == 0 or past[0] == 0 and progress[0] > 0.75:
        return fallback
    return float(lo + past[0])


def _schedule(c, plans, steps: dict, root_cm, t0: int, t1: int, fps: float, params) -> None:
    """Lay out the steps of the feet planted at both seams: taking turns (:func:`_step_order`),
    in the longest stretch where every other foot is planted, each when the body passes over it
    (:func:`_passes`)."""
    down = np.ones(t1 - t0, dtype=bool)
    for phases in plans:
        if phases is None:
            continue
        planted = np.zeros(t1 - t0, dtype=bool)
        for ph in phases:
            if ph.kind == "plant":
                planted[ph.start - t0: ph.end - t0] = True
        down &= planted
    run = max(((int(s), int(e)) for s, e in _runs(down)), key=lambda r: r[1] - r[0], default=(0, t1 - t0))
    if run[1] - run[0] < 2:
        run = (0, t1 - t0)
    # Two feet that both step alternate like a walk: their step counts differ by one at most
    # (one foot does not shuffle twice while the other waits), the foot with more steps taking
    # the first and the last. No more steps than fit in the stretch at a step's own pace: while
    # they do not fit, the foot whose steps would stay shortest takes one step fewer, as long
    # as that saves time (fewer, longer steps rather than quicker ones than a person makes).
    room = run[1] - run[0]
    way = {li: float(np.linalg.norm((c.points_cm[t1, li, 0] - c.points_cm[t0 - 1, li, 0])[[0, 2]])) for li in steps}

    def swinging(counts):
        # A foot stepping alone stands stand_min_s between its steps (as laid out below).
        stands = (max(counts.values()) - 1) * params.stand_min_s * fps if len(counts) == 1 else 0.0
        return stands + sum(n * params.swing_frames(way[li] / n, fps, c.step_speed_cm_s)
                            for li, n in counts.items())
    top = max(steps.values())
    counts = {li: max(n, top - 1) for li, n in steps.items()}
    while swinging(counts) > room and (top := max(counts.values())) > 1:
        li = min((li for li in counts if counts[li] == top), key=lambda li: way[li])
        fewer = {**counts, li: top - 1}
        if swinging(fewer) >= 0.95 * swinging(counts):
            break
        counts = fewer
    order = _step_order(c, counts, root_cm, t0, t1, params)
    if len(order) == 2 and counts[order[1]] > counts[order[0]]:
        order = order[::-1]
    turns = [li for j in range(max(counts.values())) for li in order if j < counts[li]]
    lengths = {li: way[li] / counts[li] for li in counts}
    frames = np.array([params.swing_frames(lengths[li], fps, c.step_speed_cm_s) for li in turns], dtype=float)
    lo, hi = t0 + run[0], t0 + run[1]
    room = hi - lo
    if frames.sum() > room:
        # Short of time, the steps share it by length, so that they swing equally fast: the
        # fastest foot is as slow as the stretch allows (cutting every swing by one ratio would
        # leave a long step as much faster than a short one as it was).
        way_of_turn = np.array([lengths[li] for li in turns])
        frames = np.maximum(2.0, room * way_of_turn / max(float(way_of_turn.sum()), 1e-9))
    # Each step is timed by the body: its swing is centred where the root passes the middle of
    # the step (the swinging foot passes under the body), then the swings are pushed apart so
    # they follow one another, and into the stretch. A body that does not travel along a step
    # leaves it where the even layout (all swings centred in the stretch) puts it.
    even = lo + max(0.0, (room - frames.sum()) / 2) + np.concatenate([[0.0], np.cumsum(frames)[:-1]]) + frames / 2
    done = {li: 0 for li in counts}
    centres = []
    for j, li in enumerate(turns):
        a = c.points_cm[t0 - 1, li, 0] + done[li] / counts[li] * (c.points_cm[t1, li, 0] - c.points_cm[t0 - 1, li, 0])
        b = a + (c.points_cm[t1, li, 0] - c.points_cm[t0 - 1, li, 0]) / counts[li]
        done[li] += 1
        centres.append(_passes(root_cm, a, b, lo, hi, even[j]))
    # One after another; a foot that steps twice in a row (the other foot is not stepping)
    # stands stand_min_s in between.
    after = frames + np.array([params.stand_min_s * fps if j + 1 < len(turns) and turns[j + 1] == turns[j] else 0.0
                               for j in range(len(turns))])
    starts = np.array(centres) - frames / 2
    for j in range(1, len(starts)):
        starts[j] = max(starts[j], starts[j - 1] + after[j - 1])
    starts[-1] = min(starts[-1], hi - frames[-1])            # ... and inside the stretch
    for j in range(len(starts) - 2, -1, -1):
        starts[j] = min(starts[j], starts[j + 1] - after[j])
    starts = np.maximum(starts, lo)
    edges = np.concatenate([starts, [starts[-1] + frames[-1]]])
    edges = np.clip(np.round(edges).astype(int), t0 + 1, t1 - 1)
    swings: dict[int, list] = {li: [] for li in counts}
    ends = np.clip(np.round(starts + frames).astype(int), t0 + 2, t1 - 1)
    for j, li in enumerate(turns):
        s, e = int(edges[j]), int(ends[j])
        swings[li].append((min(s, e - 2), e))
    for li, sw in swings.items():
        plans[li] = _stepper_phases(c, li, sw, t0, t1)
