"""Analytic two-bone leg IK (thigh + shin) on global positions and on local rotation matrices.

The solve is done in two rotations, so bone lengths are kept exactly (only rotations change) and
the knee keeps bending the way it did:

1. bend the knee about its own hinge axis (the normal of the hip-knee-ankle plane) until the
   hip-ankle distance equals the hip-target distance (clamped to what the leg can reach, with a
   tiny slack so the knee never locks perfectly straight, where its bending plane is undefined);
2. turn the whole leg about the hip so the ankle lands on the target and the knee lies in the
   plane through the hip, the target and the original knee's pole direction (the direction from
   the hip-ankle line to the knee before the solve), on the same side as before.

The knee's local change is therefore a pure rotation about its hinge: a knee that only had one
degree of freedom keeps only that one.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..skeleton import Skeleton, global_transforms
from ..body import Leg, toe_offset

SLACK = 1e-6   # relative: the ankle reaches at most (1 - SLACK) of the straight leg's length
POLE_WEIGHT = 1.0    # how much solve_leg's frame-to-frame pole counts (see two_bone_ik's pole_weight)
POLE_PULL = 0.1      # ... and how far (thigh lengths) each frame pulls it toward the foot's direction
_TINY = 1e-12


class IKResult(NamedTuple):
    knee: np.ndarray        # [..., 3] new knee positions
    ankle: np.ndarray       # [..., 3] new ankle positions
    hip_delta: np.ndarray   # [..., 3, 3] global rotation applied at the hip
    knee_delta: np.ndarray  # [..., 3, 3] global rotation applied at the knee (before hip_delta)
    reached: np.ndarray     # [...] bool: the target was within reach (not clamped)


def _norm(v):
    return np.linalg.norm(v, axis=-1, keepdims=True)


def _unit(v, fallback):
    """v normalised; rows shorter than a tiny length take `fallback` (already unit) instead."""
    n = _norm(v)
    ok = n > _TINY
    return np.where(ok, v / np.where(ok, n, 1.0), fallback)


def _perp(v, axis):
    """Component of v perpendicular to the unit vector `axis`."""
    return v - np.sum(v * axis, axis=-1, keepdims=True) * axis


def _any_perpendicular(u):
    """A unit vector perpendicular to each unit vector u (for degenerate geometry only)."""
    trial = np.where(np.abs(u[..., :1]) < 0.9, np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    return _unit(_perp(trial, u), np.array([0.0, 0.0, 1.0]))


def _axis_angle(axis, angle):
    """Rotation matrices [..., 3, 3] about unit `axis` [..., 3] by `angle` [...] (Rodrigues)."""
    x, y, z = axis[..., 0], axis[..., 1], axis[..., 2]
    c, s = np.cos(angle), np.sin(angle)
    t = 1.0 - c
    m = np.empty(axis.shape[:-1] + (3, 3))
    m[..., 0, 0] = c + x * x * t
    m[..., 0, 1] = x * y * t - z * s
    m[..., 0, 2] = x * z * t + y * s
    m[..., 1, 0] = y * x * t + z * s
    m[..., 1, 1] = c + y * y * t
    m[..., 1, 2] = y * z * t - x * s
    m[..., 2, 0] = z * x * t - y * s
    m[..., 2, 1] = z * y * t + x * s
    m[..., 2, 2] = c + z * z * t
    return m


def _frame(e1, e2):
    """Orthonormal frames [..., 3, 3] with columns e1, e2, e1 x e2 (e1, e2 unit and orthogonal)."""
    return np.stack([e1, e2, np.cross(e1, e2)], axis=-1)


def knee_bend(distance, thigh, shin) -> np.ndarray:
    """The knee's bend (radians, 0 = straight) that puts the ankle `distance` from the hip, for
    a thigh and a shin of these lengths (the law of cosines; clipped to what the leg can do)."""
    cos = (distance * distance - thigh ** 2 - shin ** 2) / (2.0 * thigh * shin)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def knee_reach(bend, thigh, shin) -> np.ndarray:
    """The hip-ankle distance of a knee bent by `bend` (radians): knee_bend's inverse."""
    return np.sqrt(thigh ** 2 + shin ** 2 + 2 * thigh * shin * np.cos(bend))


def two_bone_ik(hip, knee, ankle, target, pole=None, slack: float = SLACK, pole_weight: float = 0.0,
                soft: float = 0.0, bend_way=None) -> IKResult:
    """Move the ankle of a hip-knee-ankle chain onto `target`, for one frame or many.

    hip, knee, ankle, target: [..., 3] global positions (any length unit, all the same).
    pole: [..., 3] optional bending direction used where the input leg is straight (its own
    knee then gives no direction); default the direction perpendicular to the leg closest to +Z,
    the way knees bend in a +Y-up skeleton facing +Z. With `pole_weight` w > 0 the pole also
    counts where the leg bends: it is added with w times what the knee's own offset from the
    hip-ankle line lacks of the solved knee's offset. A nearly straight knee that must bend,
    whose own direction is noise, then bends towards the pole; a knee that keeps its bend keeps
    its plane; and the plane turns continuously between the two.
    bend_way: [..., 3] optional way a knee can bend (a knee bends toward where its foot points):
    the part of the input knee's offset against it (a hyperextended knee, bent backwards) does
    not count as a bend, so a leg the input holds bent backwards is solved as a straight one;
    the less the way stands out of the leg's line, the less is dropped.

    Returns new knee and ankle positions and the two global rotation changes: with G the joints'
    global rotations before, the solved ones are ``G_hip' = hip_delta @ G_hip`` and
    ``G_knee' = hip_delta @ knee_delta @ G_knee`` (knee_delta turns about the knee, hip_delta
    about the hip). A target out of reach (farther than (1 - slack) of thigh + shin, or closer
    than their difference) is clamped along the hip-target direction; ``reached`` says which.
    With `soft` > 0 the last `soft` fraction of the reach is approached exponentially (a soft
    IK: the knee never snaps out of full extension); a target softened so is not ``reached``.
    """
    hip, knee, ankle, target = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (hip, knee, ankle, target)))
    thigh, shin = knee - hip, ankle - knee
    l1, l2 = _norm(thigh), _norm(shin)
    if np.any(l1 <= _TINY) or np.any(l2 <= _TINY):
        raise ValueError("two_bone_ik: a leg bone has zero length")
    a, b = thigh / l1, shin / l2
    z = np.array([0.0, 0.0, 1.0])

    # The pole: from the hip-ankle line towards the knee, as the input leg bends.
    leg = ankle - hip
    u = _unit(leg, a)
    hint = np.broadcast_to(z, hip.shape) if pole is None else np.broadcast_to(np.asarray(pole, float), hip.shape)
    hint_perp = _unit(_perp(hint, u), _any_perpendicular(u))
    reach_max = (l1 + l2)[..., 0] * (1.0 - slack)
    reach_min = np.abs(l1 - l2)[..., 0] + slack * (l1 + l2)[..., 0]
    to_target = target - hip
    dist = _norm(to_target)[..., 0]
    d = np.clip(dist, reach_min, reach_max)
    if soft > 0:
        # Soft reach: a knee leaving full extension bends as sqrt(distance), infinitely fast at
        # the start, so over the last `soft` of the reach the ankle approaches it exponentially
        # (C1 where it starts, never quite straight) instead of snapping the knee.
        # The band starts no nearer than the input ankle's own distance, so a target on the
        # ankle changes nothing (the soft reach only ever slows a further stretch).
        band = soft * (l1 + l2)[..., 0]
        start = np.maximum(reach_max - band, np.minimum(_norm(leg)[..., 0], reach_max))
        band = np.maximum(reach_max - start, _TINY)
        over = np.maximum(dist - start, 0.0)
        d = np.where(dist > start, start + band * (1.0 - np.exp(-over / np.maximum(band, _TINY))), d)
    own = _perp(thigh, u)
    if bend_way is not None:
        # Weighted by how far the way stands out of the leg's line (sin^2 of their angle): the
        # toes of a pointed foot run nearly along the shin and say little about the knee.
        way = _perp(_unit(np.broadcast_to(np.asarray(bend_way, float), hip.shape), u), u)
        own = own - np.minimum(np.sum(own * way, axis=-1, keepdims=True), 0.0) * way
    if pole_weight > 0:
        # The hint makes up what the knee's own offset from the line lacks of the offset the
        # solved knee will have: none when the leg keeps its bend (a target on the ankle changes
        # nothing), all of it for a straight knee that must bend.
        cos_hip = (l1[..., 0] ** 2 + d * d - l2[..., 0] ** 2) / (2.0 * l1[..., 0] * d)
        needed = l1[..., 0] * np.sqrt(np.clip(1.0 - cos_hip ** 2, 0.0, 1.0))
        size = _norm(own)[..., 0]
        lack = np.maximum(0.0, needed - size)
        # ... and the knee's own direction counts as much as its offset's share of the needed
        # one, so the noise of a nearly straight knee hardly tilts the plane.
        share = np.clip(size / np.maximum(needed, _TINY), 0.0, 1.0)
        own = own * share[..., None] + (pole_weight * lack)[..., None] * hint_perp
    pole_dir = _unit(own, hint_perp)
    bent = (_norm(np.cross(a, b)) > 1e-9)[..., 0]
    pole_dir = np.where(bent[..., None], pole_dir, hint_perp)

    # 1. Knee bend about its hinge. For a straight input leg the hinge is chosen so the knee moves
    #    towards the pole: with shin = a cos(phi) - pole sin(phi), a x shin points along pole x a.
    hinge = np.where(bent[..., None], _unit(np.cross(a, b), hint_perp),
                     _unit(np.cross(pole_dir, a), _any_perpendicular(a)))
    phi = np.arctan2(_norm(np.cross(a, b))[..., 0], np.sum(a * b, axis=-1))   # 0 = straight
    phi_new = knee_bend(d, l1[..., 0], l2[..., 0])
    knee_delta = _axis_angle(hinge, phi_new - phi)
    ankle_bent = knee + np.einsum("...ij,...j->...i", knee_delta, shin)

    # 2. Swing about the hip: (hip->bent ankle, knee side) onto (hip->target, pole side).
    e1 = _unit(ankle_bent - hip, u)
    e2 = _unit(_perp(thigh, e1), _unit(_perp(pole_dir, e1), _any_perpendicular(e1)))
    f1 = _unit(to_target, e1)
    f2 = _unit(_perp(pole_dir, f1), _unit(_perp(e2, f1), _any_perpendicular(f1)))
    hip_delta = _frame(f1, f2) @ np.swapaxes(_frame(e1, e2), -1, -2)

    new_knee = hip + np.einsum("...ij,...j->...i", hip_delta, thigh)
    new_ankle = hip + np.einsum("...ij,...j->...i", hip_delta, ankle_bent - hip)
    reached = (dist >= reach_min) & (dist <= reach_max) & (np.abs(d - dist) < 1e-9 * (l1 + l2)[..., 0] + 1e-12)
    return IKResult(new_knee, new_ankle, hip_delta, knee_delta, reached)


def _global_rotation(skeleton: Skeleton, rotations: np.ndarray, joint: int) -> np.ndarray:
    """Global rotation [F, 3, 3] of one joint: the product of its ancestors' local rotations."""
    chain = []
    j = joint
    while j >= 0:
        chain.append(j)
        j = int(skeleton.parents[j])
    g = rotations[:, chain[-1]].copy()
    for k in reversed(chain[:-1]):
        g = g @ rotations[:, k]
    return g


def set_global_rotation(skeleton: Skeleton, rotations: np.ndarray, joint: int,
                        global_rot: np.ndarray, frames_mask=None) -> np.ndarray:
    """New local rotations [F, J, 3, 3] in which `joint`'s global rotation is `global_rot`
    ([F, 3, 3] or [3, 3]) on the masked frames. Its parents and every other joint's local
    rotation are untouched, so its children follow it rigidly. This is the foot fix after a leg
    IK: giving the ankle back its global rotation keeps the foot (and toes) as level, or as
    planted, as they were."""
    out = np.array(rotations, dtype=float, copy=True)
    n_frames = out.shape[0]
    mask = np.ones(n_frames, dtype=bool) if frames_mask is None else np.asarray(frames_mask, dtype=bool)
    if not mask.any():
        return out
    target = np.broadcast_to(np.asarray(global_rot, dtype=float), (n_frames, 3, 3))[mask]
    parent = int(skeleton.parents[joint])
    if parent < 0:
        out[mask, joint] = target
    else:
        g_parent = _global_rotation(skeleton, out[mask], parent)
        out[mask, joint] = np.swapaxes(g_parent, -1, -2) @ target
    return out


def _side(hip, knee, ankle):
    """The knee's offset from the hip-ankle line [..., 3]."""
    line = ankle - hip
    line = line / np.maximum(np.linalg.norm(line, axis=-1, keepdims=True), _TINY)
    return _perp(knee - hip, line)


def _coherent_ik(skeleton, rotations, root_positions, leg, mask, hip, knee, ankle, targets, slack, soft):
    """two_bone_ik frame by frame over the masked frames, each knee's pole its offset as solved a
    frame before (for the first frame of a run, the unchanged frame before it) pulled a little
    toward the way the foot points, weighted by POLE_WEIGHT: a knee the IK bends further than the
    input keeps bending the way it did a frame ago, turning only slowly toward the foot, so it
    never flips or swings round between frames, whatever the input knee does."""
    idx = np.flatnonzero(mask)
    g_rot_all, g_pos_all = global_transforms(skeleton, rotations, root_positions)
    # Knees bend the way the foot points (real takes: 95-100% of bent-knee frames); for a foot
    # without a toe point, the character's forward, its root's +Z axis (the heading convention
    # of motion_ops). Each frame pulls the pole that way by POLE_PULL of the thigh's length.
    off = toe_offset(skeleton, leg)
    forward = g_rot_all[idx, 0, :, 2] if off is None else g_rot_all[idx, leg.ankle] @ np.asarray(off, float)
    forward = forward / np.maximum(np.linalg.norm(forward, axis=-1, keepdims=True), _TINY)
    forward = forward * POLE_PULL * np.linalg.norm(skeleton.offsets[leg.knee])
    results, previous = [], None
    for m, f in enumerate(idx):
        own = _side(hip[m], knee[m], ankle[m])
        if m == 0 or idx[m - 1] != f - 1:
            before = g_pos_all[f - 1] if f > 0 else None
            previous = own if before is None else _side(before[leg.hip], before[leg.knee], before[leg.ankle])
        r = two_bone_ik(hip[m], knee[m], ankle[m], targets[m], pole=previous + forward[m], slack=slack,
                        pole_weight=POLE_WEIGHT, soft=soft, bend_way=forward[m])
        previous = _side(hip[m], r.knee, r.ankle)
        results.append(r)
    return IKResult(*(np.stack(field) for field in zip(*results)))


def solve_leg(skeleton: Skeleton, rotations: np.ndarray, root_positions: np.ndarray, leg: Leg,
              ankle_targets: np.ndarray, frames_mask=None, *, foot_rotations: np.ndarray | None = None,
              keep_foot: bool = True, pole: np.ndarray | None = None, slack: float = SLACK,
              soft: float = 0.0,
              return_reached: bool = False):
    """Local rotations [F, J, 3, 3] with `leg`'s ankle on `ankle_targets` [F, 3] (file units, the
    same as root_positions) on the frames of `frames_mask` ([F] bool, default all).

    Only the hip's and the knee's local rotations change, and with `keep_foot` the ankle's, so the
    foot keeps its global rotation from before the solve (or takes `foot_rotations` [F, 3, 3]
    when given): the IK turns the shin, and without this the foot would turn with it. Every
    other joint, and every frame outside the mask, is returned bit for bit. `pole` [F, 3] is
    passed to :func:`two_bone_ik` (used only on frames where the leg is straight); by default
    the solve runs frame by frame and each knee's pole is the offset it was solved to a frame
    before, pulled toward the foot's direction (:func:`_coherent_ik`), so a knee that passes
    through straight while the IK bends it keeps its side. With
    `return_reached`, also returns the [F] bool of frames whose target was within reach.
    """
    parents = skeleton.parents
    if parents[leg.knee] != leg.hip or parents[leg.ankle] != leg.knee:
        raise ValueError("solve_leg: hip, knee and ankle must be a parent-child chain")
    out = np.array(rotations, dtype=float, copy=True)
    n_frames = out.shape[0]
    mask = np.ones(n_frames, dtype=bool) if frames_mask is None else np.asarray(frames_mask, dtype=bool)
    reached_all = np.ones(n_frames, dtype=bool)
    if not mask.any():
        return (out, reached_all) if return_reached else out
    g_rot, g_pos = global_transforms(skeleton, out[mask], np.asarray(root_positions, float)[mask])
    targets = np.broadcast_to(np.asarray(ankle_targets, dtype=float), (n_frames, 3))[mask]
    hip, knee, ankle = g_pos[:, leg.hip], g_pos[:, leg.knee], g_pos[:, leg.ankle]
    if pole is None:
        res = _coherent_ik(skeleton, out, root_positions, leg, mask, hip, knee, ankle, targets, slack, soft)
    else:
        pole_m = np.broadcast_to(np.asarray(pole, float), (n_frames, 3))[mask]
        res = two_bone_ik(hip, knee, ankle, targets, pole=pole_m, slack=slack, soft=soft)
    parent = int(parents[leg.hip])
    g_parent = g_rot[:, parent] if parent >= 0 else np.broadcast_to(np.eye(3), g_rot[:, 0].shape)
    g_hip = res.hip_delta @ g_rot[:, leg.hip]
    g_knee = res.hip_delta @ res.knee_delta @ g_rot[:, leg.knee]
    out[mask, leg.hip] = np.swapaxes(g_parent, -1, -2) @ g_hip
    out[mask, leg.knee] = np.swapaxes(g_hip, -1, -2) @ g_knee
    if keep_foot:
        foot = g_rot[:, leg.ankle] if foot_rotations is None else \
            np.broadcast_to(np.asarray(foot_rotations, float), (n_frames, 3, 3))[mask]
        out[mask, leg.ankle] = np.swapaxes(g_knee, -1, -2) @ foot
    reached_all[mask] = res.reached
    return (out, reached_all) if return_reached else out


def swivel_leg(skeleton: Skeleton, rotations: np.ndarray, root_positions: np.ndarray, leg: Leg,
               angles: np.ndarray) -> np.ndarray:
    """Local rotations [F, J, 3, 3] with `leg`'s knee turned by `angles` [F] (radians, right-handed
    about the hip-to-ankle direction) about the line from its hip to its ankle: the ankle stays
    where it is and the foot keeps its global rotation; only the hip's and the ankle's local
    rotations change (bone lengths exact). Frames with a zero angle come back bit for bit."""
    out = np.array(rotations, dtype=float, copy=True)
    mask = np.asarray(angles, dtype=float) != 0.0
    if not mask.any():
        return out
    g_rot, g_pos = global_transforms(skeleton, out[mask], np.asarray(root_positions, float)[mask])
    axis = _unit(g_pos[:, leg.ankle] - g_pos[:, leg.hip], np.array([0.0, -1.0, 0.0]))
    turn = _axis_angle(axis, np.asarray(angles, dtype=float)[mask])
    parent = int(skeleton.parents[leg.hip])
    g_parent = g_rot[:, parent] if parent >= 0 else np.broadcast_to(np.eye(3), g_rot[:, 0].shape)
    g_hip = turn @ g_rot[:, leg.hip]
    out[mask, leg.hip] = np.swapaxes(g_parent, -1, -2) @ g_hip
    out[mask, leg.ankle] = np.swapaxes(turn @ g_rot[:, leg.knee], -1, -2) @ g_rot[:, leg.ankle]
    return out
