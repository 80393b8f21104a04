"""Step 3 of the feet: where each ankle goes on every transition frame, from the plan.

* ``plant``: the held point stays on its spot; the ankle follows from the foot's (decoded)
  orientation, so holding the ball of the foot lets the heel roll.
* ``swing``: the ankle moves from the plant before to the plant after along a minimum-jerk
  (quintic) curve, lifted by ``FinishingParams.lift`` of the step's length on a bump that, like
  the quintic, starts and ends with zero speed: the foot rises and lands straight, never
  gliding over the floor.
* ``free``: the method's ankle plus the plants' corrections, each fading over at least
  ``blend_min_s`` and slowly enough (``blend_speed_cm_s``) that letting go never pops. A free
  stretch next to a plant too short for those fades is a step instead: a swing's curve and lift
  from the frame before to the frame after, carrying on the velocities there, so a foot rises
  before it travels and comes down onto its spot rather than sliding along the floor. Longer
  free stretches leave and reach their plants upward too: the held point keeps its spot until
  the foot has risen off the floor (:func:`_leave_upward`).

A planted foot does not turn either: over a plant the foot keeps the orientation it has on
the plant's own frame (A's last, B's first, the middle of a contact of the method's; a slide
turns it from A's to B's), turns from one plant's to the next over a swing along the same
quintic, and fades back to the method's own orientation over a free stretch as the position
does, so holding one point does not sweep the other over the floor.

Then for every frame: no foot point under the floor; a free foot moving over the floor faster
than a planted one may is lifted to ``skim_cm`` (a shuffle becomes a small step); and the two
ankles keep at least ``legs_apart`` of the clips' closest horizontal approach (a free foot makes
way for a planted one), so the legs never pass through each other.

Last, :func:`pace_knees`: a knee bends and straightens no faster than the clips' knees do (or
``knee_speed_deg_s``, faster than a walk's swing, when theirs are slower). Near full extension a leg's length
hardly changes with its knee angle, so a target 1 cm nearer the hip than a straight leg's ankle
asks for a 16 degree bend at once: the knee would snap (a foot stepping down at a seam caught by
the floor, a plant held beyond reach). Paced, the foot reaches such a target a few frames late.
"""

from __future__ import annotations

import numpy as np

from .. import filters, rotation
from ..body import _runs
from ..motion_ops import smoothstep
from .contacts import SpanContacts, ankles_apart_cm
from .ik import knee_bend, knee_reach
from .params import DEFAULT, FinishingParams
from .plan import Phase, fade_frames


def quintic(u):
    """10u^3 - 15u^4 + 6u^5 on u clipped to [0, 1]: zero speed and acceleration at both ends."""
    u = np.clip(u, 0.0, 1.0)
    return u ** 3 * (10 - 15 * u + 6 * u * u)


def bump(u):
    """64 u^3 (1 - u)^3: 0 with zero speed and acceleration at both ends (a lift that starts
    with an acceleration jerks the knee at a seam), 1 at the middle."""
    u = np.clip(u, 0.0, 1.0)
    return 64 * (u * (1 - u)) ** 3


def _free(target, decoded, s: int, e: int, fps: float, params, step: bool = False) -> None:
    """Fill free frames [s, e): the decoded ankle plus the offsets of the frames before and after
    (0 at a seam), each fading out with its own length, or turned into each other when both fades
    do not fit. With `step` (a plant on either side) a stretch too short for the fades is a step
    instead (:func:`_step_between`)."""
    left, right = target[s - 1] - decoded[s - 1], target[e] - decoded[e]
    g = e - s
    k = np.arange(s, e)
    nl = fade_frames(float(np.linalg.norm(left)), fps, params)
    nr = fade_frames(float(np.linalg.norm(right)), fps, params)
    if nl + nr <= g:
        wl = 1 - smoothstep((k - (s - 1)) / (nl + 1))
        wr = 1 - smoothstep((e - k) / (nr + 1))
        corr = wl[:, None] * left + wr[:, None] * right
    elif step:
        _step_between(target, s, e, fps, params)
        return
    else:
        corr = left + smoothstep((k - (s - 1)) / (g + 1))[:, None] * (right - left)
    target[s:e] = decoded[s:e] + corr


def _step_between(target, s: int, e: int, fps: float, params) -> None:
    """Frames [s, e) of a foot leaving or landing on a plant with too little time for the
    corrections to fade: a step from the frame before to the frame after, on a swing's curve
    and lift (it rises before it travels, instead of sliding over the floor at the decoded
    foot's speed). Each end carries on the velocity the foot has there (nought on a plant),
    decaying over blend_min_s as a turning foot coasts to rest, so neither end jolts."""
    j = np.arange(1, e - s + 1, dtype=float)
    tau = max(1.0, params.blend_min_s * fps)
    v0 = target[s - 1] - target[s - 2] if s >= 2 else np.zeros(3)
    v1 = target[e + 1] - target[e] if e + 1 < len(target) else np.zeros(3)
    coast0 = (tau * (1 - np.exp(-j / tau)))[:, None] * v0
    coast1 = (tau * (1 - np.exp(-j[::-1] / tau)))[:, None] * v1
    _swing(target, s, e, params.lift(float(np.linalg.norm((target[e] - target[s - 1])[[0, 2]]))))
    q = quintic(j / (e - s + 1))[:, None]
    target[s:e] += (1 - q) * coast0 - q * coast1


def _swing(target, s: int, e: int, lift_cm: float, lead: float = 0.0) -> None:
    """A step's frames [s, e) from target[s - 1] to target[e]: the foot lifts by lift_cm (a bump
    peaking mid-swing) and travels on a quintic that starts `lead` of the swing after the lift
    and arrives as long before the landing (the foot rises off its spot, then is carried)."""
    start, end = target[s - 1], target[e]
    u = (np.arange(s, e) - (s - 1)) / (e - s + 1)
    carried = (u - lead) / (1.0 - 2.0 * lead)
    target[s:e] = start + quintic(carried)[:, None] * (end - start)
    target[s:e, 1] += lift_cm * bump(u)


def held_frames(plans: list[list[Phase]], n_frames: int, t0: int, t1: int) -> np.ndarray:
    """[F, L] bool: the foot is held (a plant, or a real frame of A or B)."""
    held = np.zeros((n_frames, len(plans)), dtype=bool)
    held[:t0] = True
    held[t1:] = True
    for li, phases in enumerate(plans):
        for ph in phases:
            if ph.kind == "plant":
                held[ph.start:ph.end, li] = True
    return held


def _turn(r0: np.ndarray, r1: np.ndarray, w: np.ndarray) -> np.ndarray:
    """[n, 3, 3] rotations from r0 to r1 (each [3, 3]) at weights w [n] in [0, 1]."""
    return rotation.slerp_matrices([0.0, 1.0], np.stack([r0, r1]), np.clip(w, 0.0, 1.0))


def _coast(before: np.ndarray, edge: np.ndarray, tau: float, undo: np.ndarray) -> np.ndarray:
    """[n, 3, 3] world rotations that carry on the turn from `before` to `edge` (one frame
    apart) for n = len(undo) frames after `edge`, its rate decaying with time constant tau
    frames: the turn comes to rest after tau x the last frame's turn, smoothly; less `undo`
    [n] (0..1) of the whole of it."""
    step = rotation.as_rotvec(rotation.multiply(rotation.from_matrix(edge), rotation.inverse(rotation.from_matrix(before))))
    k = np.arange(1, len(undo) + 1)
    angle = tau * (1.0 - np.exp(-k / tau)) - undo * tau * (1.0 - np.exp(-len(undo) / tau))
    return rotation.matrix_from_rotvec(angle[:, None] * step[None])


def foot_orientations(c: SpanContacts, plans: list[list[Phase]], t0: int, t1: int, fps: float,
                      params: FinishingParams = DEFAULT) -> np.ndarray:
    """[F, L, 3, 3] each foot's global rotation: held over plants, turned over swings, faded to
    the decoded one over free stretches (module docstring); outside [t0, t1) the decoded."""
    rot = c.foot_rot.copy()
    for li, phases in enumerate(plans):
        r = rot[:, li]
        for ph in phases:
            if ph.kind != "plant" or ph.info.get("slide"):
                continue
            if ph.start == t0 and ph.end == t1 and c.a_plant[li] is not None and c.b_plant[li] is not None:
                u = smoothstep((np.arange(t0, t1) - (t0 - 1)) / (t1 - t0 + 1))
                r[t0:t1] = _turn(c.foot_rot[t0 - 1, li], c.foot_rot[t1, li], u)
            else:
                anchor = t0 - 1 if ph.start == t0 else t1 if ph.end == t1 else (ph.start + ph.end) // 2
                r[ph.start:ph.end] = c.foot_rot[anchor, li]
                if ph.info.get("stand"):
                    r[ph.start:ph.end] = flat_rotations(r[ph.start:ph.end], c.toe_cm[li],
                                                        float(c.stand_drop_cm[li]))
            # A foot still turning at a seam (a heel rising at push-off) comes to rest over the
            # shortest fade instead of stopping dead: the clip's turn rate, decaying.
            # A plant from seam to seam takes each coast back over its length (smoothly), so
            # that it still meets the other seam exactly.
            n, tau = ph.end - ph.start, params.blend_min_s * fps
            both = ph.start == t0 and ph.end == t1
            undo = smoothstep(np.arange(1, n + 1) / (n + 1)) if both else np.zeros(n)
            if ph.start == t0:
                r[ph.start:ph.end] = _coast(c.foot_rot[t0 - 2, li], c.foot_rot[t0 - 1, li], tau, undo) \
                    @ r[ph.start:ph.end]
            if ph.end == t1:
                back = _coast(c.foot_rot[t1 + 1, li], c.foot_rot[t1, li], tau, undo)
                r[ph.start:ph.end] = back[::-1] @ r[ph.start:ph.end]
        for ph in phases:
            if ph.kind == "plant" and not ph.info.get("slide"):
                _settle(r, ph, c, li, t1, fps, params)
        for ph in phases:
            if ph.kind == "swing" or ph.info.get("slide"):
                # A swing, or a slide from one plant to the next, turns the foot from the
                # plant's orientation before to the one after.
                u = (np.arange(ph.start, ph.end) - (ph.start - 1)) / (ph.end - ph.start + 1)
                r[ph.start:ph.end] = _turn(r[ph.start - 1], r[ph.end], quintic(u) if ph.kind == "swing" else smoothstep(u))
        for ph in phases:
            if ph.kind == "free":
                s, e = ph.start, ph.end
                k = np.arange(s, e)
                dec = rotation.from_matrix(c.foot_rot[s:e, li])
                left = rotation.as_rotvec(rotation.multiply(rotation.inverse(rotation.from_matrix(c.foot_rot[s - 1, li])), rotation.from_matrix(r[s - 1])))
                right = rotation.as_rotvec(rotation.multiply(rotation.inverse(rotation.from_matrix(c.foot_rot[e, li])), rotation.from_matrix(r[e])))
                n = max(1, int(round(params.blend_min_s * fps)))
                wl = 1 - smoothstep((k - (s - 1)) / (n + 1))
                wr = 1 - smoothstep((e - k) / (n + 1))
                r[s:e] = rotation.as_matrix(rotation.multiply(dec, rotation.from_rotvec(wl[:, None] * left + wr[:, None] * right)))
    return rot


def flat_rotations(r: np.ndarray, toe_cm: np.ndarray, drop_cm: float) -> np.ndarray:
    """[n, 3, 3] foot rotations `r` [n, 3, 3] pitched (about the horizontal axis across the
    foot, heading kept) so that the toe point `toe_cm` (in the foot's frame) lies `drop_cm`
    above the ankle, as on the foot's flat, planted frames."""
    v = np.einsum("nij,j->ni", r, toe_cm)
    length = float(np.linalg.norm(toe_cm))
    flat = np.hypot(v[:, 0], v[:, 2])
    if length < 1e-9 or not (flat > 1e-9).all():
        return r
    drop = float(np.clip(drop_cm, -length, length))
    want = np.concatenate([v[:, [0]] / flat[:, None], np.zeros((len(v), 1)), v[:, [2]] / flat[:, None]], axis=1)
    want = want * np.sqrt(length ** 2 - drop ** 2)
    want[:, 1] = drop
    axis = np.cross(v, want)
    sin = np.linalg.norm(axis, axis=1)
    angle = np.arctan2(sin, np.einsum("ni,ni->n", v, want))
    turn = axis * (angle / np.maximum(sin, 1e-12))[:, None]
    return rotation.matrix_from_rotvec(turn) @ r


def _settle(r: np.ndarray, ph: Phase, c: SpanContacts, li: int, t1: int, fps: float,
            params: FinishingParams) -> None:
    """A plant longer than two settle_s brings its foot down flat (:func:`flat_rotations`, the
    toe point as far above or below the ankle as when the foot stands) over settle_s from its
    start, and holds it flat; one that ends on B's seam turns back to B's orientation over the
    last settle_s. Shorter plants (a walk's stance) keep the orientation they have. A foot held
    by its toe settles only as far as the leg still reaches the ankle (a rear foot on its toes
    behind a straight leg stays up: setting the heel down would need the hips lower). A foot
    only settles by bringing its free point down: a foot held by the ankle with its toe already
    lower than flat (the heel up) would lift the toe off the floor, so it keeps its orientation."""
    n = int(round(params.settle_s * fps))
    s, e = ph.start, ph.end
    if e - s <= 2 * n or n < 1:
        return
    k = np.arange(s, e)
    w = smoothstep((k - (s - 1)) / (n + 1))
    if e == t1:
        w = np.minimum(w, smoothstep((e - k) / (n + 1)))
    drop = float(c.stand_drop_cm[li])
    toe_up = float(np.median((r[s:e] @ c.toe_cm[li])[:, 1]))        # the toe above the ankle now
    if (drop - toe_up if ph.point == 0 else toe_up - drop) > 0:
        return                  # flat would lift the free point off the floor: it stays as it is
    target = flat_rotations(r[s:e], c.toe_cm[li], drop)
    turn = rotation.as_rotvec(rotation.multiply(rotation.from_matrix(target),
                                                rotation.inverse(rotation.from_matrix(r[s:e]))))
    for depth in (1.0, 0.75, 0.5, 0.25, 0.0):
        settled = rotation.matrix_from_rotvec((depth * w)[:, None] * turn) @ r[s:e]
        if ph.point == 0:
            break
        ankle = ph.positions - np.einsum("nij,j->ni", settled, c.toe_cm[li])
        if (np.linalg.norm(ankle - c.hips_cm[s:e, li], axis=1) <= c.leg_cm[li] * (1 - params.soft_reach)).all():
            break
    r[s:e] = settled


def ankle_targets(c: SpanContacts, plans: list[list[Phase]], t0: int, t1: int, fps: float,
                  params: FinishingParams = DEFAULT, feet_rot: np.ndarray | None = None) -> np.ndarray:
    """[F, L, 3] ankle targets (cm) for the span; outside [t0, t1) the decoded ankles. `feet_rot`
    [F, L, 3, 3] are the feet's orientations (:func:`foot_orientations`; the decoded ones when
    None), which place each foot's toe point relative to its ankle."""
    pts = c.points_cm
    feet_rot = c.foot_rot if feet_rot is None else feet_rot
    rel = np.zeros_like(pts)                        # [F, L, 2, 3] each point from its ankle
    rel[:, :, 1] = np.einsum("flij,lj->fli", feet_rot, c.toe_cm)
    decoded = pts[:, :, 0]
    targets = decoded.copy()
    held = held_frames(plans, len(pts), t0, t1)
    for li, phases in enumerate(plans):
        tgt = targets[:, li]
        for ph in phases:
            if ph.kind == "plant":
                k = np.arange(ph.start, ph.end)
                tgt[k] = ph.positions - rel[k, li, ph.point]
        for ph in phases:
            if ph.kind == "swing":
                _swing(tgt, ph.start, ph.end, params.lift(ph.length_cm), params.lift_lead)
        for ph in phases:
            if ph.kind == "free":
                _free(tgt, decoded[:, li], ph.start, ph.end, fps, params,
                      (ph.start > t0 and held[ph.start - 1, li]) or (ph.end < t1 and held[ph.end, li]))
        swinging = np.zeros(len(pts), dtype=bool)
        for ph in phases:
            if ph.kind == "swing":
                swinging[ph.start:ph.end] = True
        lift = _skim_lift(tgt, rel[:, li], c.planted_cm[li], held[:, li] | swinging, fps, params)
        # The floor for every point; the skim lift raises a gliding foot toward its planted height
        # + lift. A point below its planted height but within the depth the clips' own contacts
        # reach (ground.floor_cm) is on the ground: it rises that deficit too, in step with the
        # lift (no jump where the lift starts), so it clears the floor as far as any other. Below
        # that depth (uneven ground: B's floor lower at its seam) it rises by the lift and that
        # depth only, instead of hovering at A's level.
        floor = np.max(c.floor_cm[li][None] - rel[:, li, :, 1], axis=1)
        height = tgt[:, None, 1] + rel[:, li, :, 1]                                   # [F, 2]
        deficit = np.maximum(0.0, c.planted_cm[li][None] - np.maximum(height, c.ground.floor_cm))
        skim = np.max(np.minimum(c.planted_cm[li][None] + lift[:, None] - rel[:, li, :, 1],
                                 tgt[:, None, 1] + lift[:, None] * (1.0 + deficit / params.skim_cm)), axis=1)
        needed = np.maximum(floor, np.where(lift > 0, skim, -np.inf))
        inside = np.zeros(len(pts), dtype=bool)
        inside[t0:t1] = True
        tgt[inside, 1] = np.maximum(tgt[inside, 1], needed[inside])
        _leave_upward(tgt, phases, rel[:, li], c.planted_cm[li], fps, params)
    if len(c.legs) == 2:
        _keep_apart(targets, c, held, t0, t1, fps, params)
    return targets


def _leave_upward(tgt, phases, rel, planted, fps: float, params) -> None:
    """A foot let go of a plant into free motion leaves it upward: the plant's held point keeps
    its spot (horizontally) until it is skim_cm above its planted height, then the offset from
    where the free motion has it fades out (fade_frames, so letting go adds at most
    blend_speed_cm_s); the same backwards into a plant after a free stretch (it comes down
    onto its spot). The method's motion near the floor would otherwise drag the point over it
    while the skim lift rises (a toe sliding forward as the heel comes up). The hold ends early
    enough for the fade to finish inside the stretch."""
    for i, ph in enumerate(phases):
        if ph.kind != "free":
            continue
        for side in (-1, 1):
            nb = i + side
            if not (0 <= nb < len(phases)) or phases[nb].kind != "plant":
                continue
            p = phases[nb].point
            edge = ph.start - 1 if side < 0 else ph.end          # the plant's frame next to the stretch
            spot = tgt[edge, [0, 2]] + rel[edge, p, [0, 2]]
            # The stretch's frames from the plant's side outward; held while the point is low.
            frames = list(range(ph.start, ph.end) if side < 0 else range(ph.end - 1, ph.start - 1, -1))
            held = []
            for k in frames:
                if tgt[k, 1] + rel[k, p, 1] >= planted[p] + params.skim_cm:
                    break
                held.append(k)
            # Held no longer than leaves room to fade the offset out before the stretch ends.
            while held:
                rest = frames[len(held):]
                offset = (spot - rel[rest[0], p, [0, 2]]) - tgt[rest[0], [0, 2]] if rest else np.zeros(2)
                n = fade_frames(float(np.linalg.norm(offset)), fps, params)
                if len(rest) >= n + 1:
                    break
                held.pop()
            if not held:
                continue
            for k in held:
                tgt[k, [0, 2]] = spot - rel[k, p, [0, 2]]
            for m, k in enumerate(rest[:n]):
                tgt[k, [0, 2]] += offset * (1.0 - smoothstep((m + 1) / (n + 1)))


def _skim_rise(n_free: int, fps: float, params) -> float:
    """Frames a free stretch of n_free frames lifts (and lowers) a foot over: skim_rise_s, or a
    third of a stretch too short for two of those."""
    return float(np.clip(n_free / 3.0, 1.0, max(1.0, params.skim_rise_s * fps)))


def _skim_lift(target, rel, planted, fixed, fps: float, params) -> np.ndarray:
    """[F] clearance (cm) for a free foot gliding over the floor (a point within skim_cm of its
    planted height `planted` [2]): full on its gliding frames, fading with the distance to them
    and to its held frames along a smoothstep over skim_rise_s."""
    points = target[:, None, :] + rel
    speed = np.zeros(len(target))
    speed[1:] = np.linalg.norm(np.diff(points[..., [0, 2]], axis=0), axis=2).max(axis=1) * fps
    low = (points[..., 1] - planted[None]).min(axis=1) < params.skim_cm
    skim = ~fixed & low & (speed > params.skim_speed_cm_s)
    if not skim.any():
        return np.zeros(len(target))
    # The lift rises over skim_rise_s, or over a third of a free stretch too short for that (a
    # foot gliding between A's seam and a plant a quarter second later still clears the floor).
    rise = np.full(len(target), max(1.0, params.skim_rise_s * fps))
    for s, e in _runs(~fixed):
        rise[s:e] = _skim_rise(e - s, fps, params)
    near = 1.0 - filters.distance_to_false(~skim) / rise
    away = filters.distance_to_false(~fixed) / rise
    return params.skim_cm * smoothstep(np.clip(np.minimum(near, away), 0.0, 1.0))


def hips_side(c: SpanContacts, s: int, e: int) -> np.ndarray:
    """[2] the hips' mean horizontal offset (XZ, right minus left) over frames [s, e)."""
    return (c.hips_cm[s:e, 1] - c.hips_cm[s:e, 0])[:, [0, 2]].mean(axis=0)


def _keep_apart(targets, c: SpanContacts, held, t0: int, t1: int, fps: float, params) -> None:
    """Where the ankles come closer (horizontally) than legs_apart x the clips' closest approach,
    the free foot goes around the other (both halves when both are free; a held foot stays).

    Per run of such frames, the free foot is moved along one direction for the whole run, their
    offset where they come closest (a foot passing by the other bows out around it; one that
    would move into it keeps off on its side), by the least distance that keeps every frame of
    the run apart. The bow fades in before the run and out after it like any correction
    (:func:`.plan.fade_frames`), within the foot's free frames.
    A push frame by frame, away from the other ankle, turns half a circle in one frame where the
    feet cross."""
    least = ankles_apart_cm(c, t0, t1, params)
    if least <= 0:
        return
    share = (~held).astype(float)                                  # [F, 2] who makes way
    for _ in range(2):                                             # a second pass for what the first bow moved
        v = (targets[:, 1] - targets[:, 0])[:, [0, 2]]             # [F, 2] right minus left, XZ
        close = np.linalg.norm(v, axis=1) < least
        close[:t0] = close[t1:] = False
        close &= share.sum(axis=1) > 0
        if not close.any():
            return
        for s, e in _runs(close):
            s, e = int(s), int(e)
            lo, hi = s, e                                          # the step(s) the run lies in
            while lo > t0 and not held[lo - 1].all():
                lo -= 1
            while hi < t1 and not held[hi].all():
                hi += 1
            u = bow_direction(v[s - 1:e + 1], least, hips_side(c, s - 1, e + 1), v[hi] - v[lo - 1])
            d = v[s:e]
            along = d @ u
            across2 = np.maximum(0.0, least * least - (np.sum(d * d, axis=1) - along ** 2))
            need = float(np.max(np.maximum(0.0, np.sqrt(across2) - along)))
            for li, sign in ((0, -1.0), (1, 1.0)):
                part = share[s:e, li].max() / max(share[s:e].max(axis=0).sum(), 1e-9)
                if part > 0:
                    w = bow_weights(~held[:, li], s, e, need * part, fps, params)
                    targets[:, li, 0] += sign * part * need * w * u[0]
                    targets[:, li, 2] += sign * part * need * w * u[1]


def bow_direction(v: np.ndarray, least: float, side: np.ndarray | None = None,
                  step: np.ndarray | None = None) -> np.ndarray:
    """[2] unit direction (XZ) that moves the right ankle away from the left over a run of their
    offsets `v` [n, 2] (the frame before the run to the frame after).

    A leg swinging past the standing one, as a walker's does (`step` [2], how their offset
    changes over the whole step around the run, at least `least` and more across the hips'
    offset `side` [2], right minus left, than along it): across that step, on the hips' side.
    The leg goes round the other on its own side; the side its foot happens to be on where they
    come closest says nothing when the path runs straight through the other foot (a step into
    crossed feet), and a knee kept on its hip's side while the foot is pushed to the other makes
    the shins an X. A step along the hips' line that crosses the other leg (a cross-over), a foot
    moving into the other, or no hips or step given: their offset where they come closest (in
    front or behind; back the way it came), or, where they meet exactly, across the relative
    motion on the side of their mean offset."""
    if side is not None and step is not None:
        length = float(np.linalg.norm(step))
        if length >= least:
            along = step / length
            across = side - (side @ along) * along
            if float(np.linalg.norm(across)) > abs(float(side @ along)):
                return across / float(np.linalg.norm(across))
    k = int(np.argmin(np.linalg.norm(v, axis=1)))
    closest = float(np.linalg.norm(v[k]))
    if closest > 1e-3 * least:
        return v[k] / closest
    chord = v[-1] - v[0]
    if np.linalg.norm(chord) < 1e-9:
        return np.array([1.0, 0.0])
    u = np.array([-chord[1], chord[0]]) / np.linalg.norm(chord)
    return u if float(v.mean(axis=0) @ u) >= 0 else -u


def bow_weights(free: np.ndarray, s: int, e: int, size_cm: float, fps: float, params) -> np.ndarray:
    """[F] weights of a correction of size_cm needed over [s, e): 1 there, fading in before and
    out after over what such a correction takes (:func:`.plan.fade_frames`), within the foot's
    free frames around the run (0 on its held frames). Where the free frames leave no room for
    a whole fade (a run starting at a seam), the fade keeps its length and finishes inside the
    run: a few frames short of the correction rather than a jump at the seam."""
    w = np.zeros(len(free))
    lo = s
    while lo > 0 and free[lo - 1]:
        lo -= 1
    hi = e
    while hi < len(free) and free[hi]:
        hi += 1
    n = fade_frames(size_cm, fps, params)
    a = max(lo, s - n)                  # the fade in starts here ...
    b = min(hi, e + n)                  # ... and the fade out ends here
    k = np.arange(lo, hi)
    rise = smoothstep((k - (a - 1)) / (n + 1))
    fall = smoothstep((b - k) / (n + 1))
    w[lo:hi] = np.minimum(rise, fall)
    return w


def pace_knees(targets: np.ndarray, c: SpanContacts, thigh_cm: np.ndarray, shin_cm: np.ndarray, t0: int, t1: int,
               fps: float, params: FinishingParams = DEFAULT) -> np.ndarray:
    """[F, L, 3] ankle targets (cm) whose knee bends change no faster than allowed: per frame the
    fastest of the clips' knees over the span's frames of A and B, ``knee_speed_deg_s``, and the
    method's own knee on that frame. Forward from A's last frame, then backward from B's first;
    a paced target moves along its line to the hip to the distance of the paced bend. Frames
    that need no pacing keep their targets exactly."""
    out = np.array(targets, dtype=float)
    floor = np.radians(params.knee_speed_deg_s) / fps
    for li in range(len(c.legs)):
        hip = c.hips_cm[:, li]
        own = knee_bend(np.linalg.norm(c.points_cm[:, li, 0] - hip, axis=1), thigh_cm[li], shin_cm[li])
        step = np.abs(np.diff(own))                                   # [F - 1] the method's own
        clips = max(step[:t0 - 1].max(initial=0.0), step[t1:].max(initial=0.0))
        allowed = np.maximum(step, max(clips, floor))
        line = out[:, li] - hip
        dist = np.linalg.norm(line, axis=1)
        want = knee_bend(dist, thigh_cm[li], shin_cm[li])
        bend = want.copy()
        for k in range(t0, t1):
            bend[k] = np.clip(bend[k], bend[k - 1] - allowed[k - 1], bend[k - 1] + allowed[k - 1])
        for k in range(t1 - 1, t0 - 1, -1):
            bend[k] = np.clip(bend[k], bend[k + 1] - allowed[k], bend[k + 1] + allowed[k])
        paced = np.flatnonzero(np.abs(bend - want) > 1e-12)
        paced = paced[(paced >= t0) & (paced < t1)]
        if len(paced) == 0:
            continue
        reach = knee_reach(bend[paced], thigh_cm[li], shin_cm[li])
        out[paced, li] = hip[paced] + line[paced] * (reach / np.maximum(dist[paced], 1e-9))[:, None]
    return out
