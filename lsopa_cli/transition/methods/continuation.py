"""continuation: velocity-matched Hermite, bent toward the way A and B themselves move.

Repeated and cyclic motion (walks, jogs, jumping jacks) carries on through a gap in a way a
cubic cannot follow. This method looks for that in the clips themselves:

1. Forward: the frame j in A's last SEARCH_S seconds (and at least K+1 frames before A's end)
   whose pose and velocity best match A's last frame. A's frames j+1..j+K, re-anchored on A's
   last frame (each joint's rotation as a change from frame j applied to A's last rotation, the
   root's travel turned by the heading difference), are how A would carry on.
2. Backward: the same from B's first frame into B's first SEARCH_S seconds, in reverse time.
3. The two continuations are cross-faded with a smoothstep weight; each starts exactly on its
   own clip's end frame, so the cross-fade meets A and B.
4. A gate decides how much of it to trust. d_A and d_B are the match distances: the RMS over
   joints of the position mismatch in the heading frame (cm) plus MATCH_VELOCITY_S seconds of
   the RMS velocity mismatch (cm/s). Only a clip that really repeats near its seam has a close
   match. The result is the Hermite curve (end velocities over two frames) slerped toward the
   cross-faded continuation by g = exp(-(max(d_A, d_B) / SIGMA_CM)^2): where neither clip
   repeats, g is ~0 and this is the Hermite curve.

SIGMA_CM was chosen on the CMU gap-filling suite (docs/results.md says so next to its numbers).

Gaps of transition.motion_graph.PARAMS.min_gap_s (1.25 s) or longer are made of the clips' own
frames (and a --library's) by the motion graph (transition/motion_graph.py), its bridges by the
short-gap curve above. Where the graph finds no path, gaps longer than transition.gap.LONG_GAP_S
are filled as before (`_long_fill`): A eases into the pose the clips stand best in (`rest_frame`), stays,
and eases out into B, each part along the curve of hermite.faded (which fades a part's end
velocities only when the part itself is longer than LONG_GAP_S, and carries them otherwise;
the rest pose's side has none), so a 2-4 s transition neither swings
through a pose in neither clip, nor holds one halfway between a stride and a kick, nor glides.
"""

from __future__ import annotations

import numpy as np

from ...motion_ops import heading, yaw_matrix
from ...body import legs, motion_foot_points_cm
from ...skeleton import global_transforms
from ..gap import LONG_GAP_S, smoothstep
from .. import motion_graph
from ..rotations import slerp_towards
from .base import PoseMethod
from .hermite import faded, hermite
from .slerp import fractions

SEARCH_S = 2.0            # how far into each clip a matching frame is looked for
MATCH_VELOCITY_S = 1 / 30  # weight of the velocity mismatch against the position mismatch
SIGMA_CM = 7.0            # gate width on the worse of the two match distances
MIN_CANDIDATES = 10       # fewer candidate frames than this: no continuation, plain Hermite


def _pose_features(skeleton, rotations, root, fps):
    """Joint positions relative to the root in its heading frame [F, J, 3] (cm), and their
    velocities (cm/s)."""
    p = global_transforms(skeleton, rotations, root)[1] * skeleton.unit_cm
    turn = np.swapaxes(yaw_matrix(heading(rotations[:, 0])), -1, -2)
    rel = np.einsum("fab,fjb->fja", turn, p - p[:, :1])
    vel = np.gradient(rel, axis=0) * fps if len(rel) > 1 else np.zeros_like(rel)
    return rel, vel


def _best_match(rel, vel, target: int, candidates: np.ndarray):
    """(frame, distance in cm) of the candidate closest to the target frame."""
    d_pos = np.sqrt(((rel[candidates] - rel[target]) ** 2).sum(-1).mean(-1))
    d_vel = np.sqrt(((vel[candidates] - vel[target]) ** 2).sum(-1).mean(-1))
    d = d_pos + MATCH_VELOCITY_S * d_vel
    best = int(np.argmin(d))
    return int(candidates[best]), float(d[best])


def _carry_on(rotations, root, t: int, j: int, k: int):
    """Frames j+1..j+k re-anchored on frame t: rotations [k, J, 3, 3], root [k, 3]."""
    idx = np.arange(j + 1, j + k + 1)
    rots = rotations[t][None] @ (np.swapaxes(rotations[j], -1, -2)[None] @ rotations[idx])
    turn = yaw_matrix(heading(rotations[t, 0]) - heading(rotations[j, 0]))
    pos = root[t] + (root[idx] - root[j]) @ turn.T
    pos[:, 1] = root[idx, 1] + (root[t, 1] - root[j, 1])
    return rots, pos


def continuations(gap):
    """(forward, backward) continuations [(rots, root)] and their match distances (cm), or None
    when a clip is too short to search."""
    k, fps, sk = gap.n_frames, gap.fps, gap.skeleton
    n_search = int(round(SEARCH_S * fps)) + 1
    a_rot, a_root = gap.a_rotations[-n_search:], gap.a_root[-n_search:]
    b_rot, b_root = gap.b_rotations[:n_search][::-1], gap.b_root[:n_search][::-1]   # B reversed
    found = []
    for rot, root in ((a_rot, a_root), (b_rot, b_root)):
        last = len(rot) - 1
        candidates = np.arange(0, last - k - 1)
        if len(candidates) < MIN_CANDIDATES:
            return None
        rel, vel = _pose_features(sk, rot, root, fps)
        j, dist = _best_match(rel, vel, last, candidates)
        found.append((_carry_on(rot, root, last, j, k), dist))
    (fwd, d_a), ((b_rots, b_pos), d_b) = found
    return fwd, (b_rots[::-1], b_pos[::-1]), d_a, d_b


REST_S = 2.0              # how far into each clip a pose to rest in is looked for
REST_SPEED_S = 0.02       # weight of the joint speed (cm/s) against the feet's height (cm)
REST_NEAR = 0.5           # weight of the distance (cm) to the nearer end pose
REST_AT = 0.35            # a long transition reaches its rest pose at this fraction, and leaves
                          # it at 1 - REST_AT


def rest_frame(gap):
    """(rotations [J, 3, 3], root [3]) of the frame in A's last and B's first REST_S seconds
    that stands best: both feet lowest (the higher of the two legs' lowest foot points over the
    ground), the body slowest (RMS joint speed, weighted by REST_SPEED_S) and the pose nearest
    A's last or B's first (weighted by REST_NEAR)."""
    sk, fps = gap.skeleton, gap.fps
    n = int(round(REST_S * fps))
    rot = np.concatenate([gap.a_rotations[-n:], gap.b_rotations[:n]])
    root = np.concatenate([gap.a_root[-n:], gap.b_root[:n]])
    leg_list = legs(sk)
    if not leg_list or len(rot) < 3:
        return None
    pts = motion_foot_points_cm(sk, rot, root, leg_list)[..., 1]          # [F, L, 2]
    standing = pts.min(axis=2).max(axis=1) - pts.min()                     # [F]
    rel, vel = _pose_features(sk, rot, root, fps)
    speed = np.sqrt((vel ** 2).sum(-1).mean(-1))
    n_a = len(gap.a_rotations[-n:])
    # A's and B's frames are separate clips: their joint frame's speed across is not a speed.
    speed[n_a - 1: n_a + 1] = np.inf
    # ... and a rest pose is near the poses the transition leaves and enters (a deep squat two
    # seconds before A's end stands well, but is not where a standing A goes to rest): the RMS
    # joint distance (root-relative, cm) plus the root-height difference to the nearer end.
    unit = sk.unit_cm
    away = np.minimum(*(np.sqrt(((rel - rel[e]) ** 2).sum(-1).mean(-1)) + np.abs(root[:, 1] - root[e, 1]) * unit
                        for e in (n_a - 1, n_a)))
    best = int(np.argmin(standing + REST_SPEED_S * speed + REST_NEAR * away))
    return rot[best], root[best]


def _long_fill(gap):
    """A long gap: A eases into the clips' best standing pose (rest_frame), stays, and eases out
    into B (each part the faded curve of hermite.faded, zero velocity at the rest pose), so a
    2-4 s transition is a person settling and setting off rather than one pose held halfway
    between a stride and a kick. The root's planar path and rotation are the whole gap's faded
    curve (each part's own would overshoot a turn A ends in and come back); the rest pose is
    turned to that heading."""
    k, fps = gap.n_frames, gap.fps
    ends = gap.a_rotations[-3:], gap.a_root[-3:], gap.b_rotations[:3], gap.b_root[:3], k
    rots, root = faded(*ends, fps, span=2)
    found = rest_frame(gap)
    if found is None:
        return rots, root
    ease = max(1, int(round(REST_AT * k)))          # frames into the rest pose, and out of it
    hold = k - 2 * ease
    if hold < 1:
        return rots, root
    rest_rot, rest_root = found

    def rest_at(i):                  # the rest pose on transition frame i, on the whole gap's path
        r = rest_rot.copy()
        r[0] = rots[i, 0]
        pos = root[i].copy()
        pos[1] = rest_root[1]
        return np.repeat(r[None], 3, 0), np.repeat(pos[None], 3, 0)
    out_rot, out_pos = rots.copy(), root.copy()
    r1, p1 = faded(gap.a_rotations[-3:], gap.a_root[-3:], *rest_at(ease), ease, fps, span=2)
    r3, p3 = faded(*rest_at(ease + hold - 1), gap.b_rotations[:3], gap.b_root[:3], ease, fps, span=2)
    out_rot[:ease], out_pos[:ease, 1] = r1, p1[:, 1]
    out_rot[ease:ease + hold] = rest_rot       # (its root rotation is set with all the others below)
    out_pos[ease:ease + hold, 1] = rest_root[1]
    out_rot[ease + hold:], out_pos[ease + hold:, 1] = r3, p3[:, 1]
    out_rot[:, 0] = rots[:, 0]        # the root turns along the whole gap's curve, never back
    return out_rot, out_pos


def _short_fill(gap):
    """The short-gap curve: Hermite bent toward the clips' continuations."""
    k = gap.n_frames
    ends = gap.a_rotations[-3:], gap.a_root[-3:], gap.b_rotations[:3], gap.b_root[:3], k
    rots, root = hermite(*ends, span=2)
    found = continuations(gap)
    if found is None:
        return rots, root
    (f_rot, f_pos), (g_rot, g_pos), d_a, d_b = found
    w = smoothstep(fractions(k))
    c_rot = slerp_towards(f_rot, g_rot, w)
    c_pos = (1 - w)[:, None] * f_pos + w[:, None] * g_pos
    g = float(np.exp(-(max(d_a, d_b) / SIGMA_CM) ** 2))
    return slerp_towards(rots, c_rot, np.full(k, g)), (1 - g) * root + g * c_pos


def fill(gap):
    """A gap of motion_graph.PARAMS.min_gap_s or longer is made of the clips' own frames (and the
    library's) by the motion graph, its joins and any bridge by the short-gap curve; where the
    graph finds no path, the long fill (a rest pose) above LONG_GAP_S; shorter gaps, the curve."""
    seconds = (gap.n_frames + 1) / gap.fps
    if from_frames(seconds):
        found = motion_graph.fill(gap, _short_fill, library=gap.library)
        if found is not None:
            return found
    if seconds > LONG_GAP_S:
        return _long_fill(gap)
    return _short_fill(gap)


def from_frames(seconds: float) -> bool:
    """Whether fill makes a gap of `seconds` of the clips' own frames (the motion graph)."""
    return seconds >= motion_graph.PARAMS.min_gap_s


METHOD = PoseMethod("continuation", "Hermite bent toward a phase-aligned continuation of A and B", fill,
                    own_frames=from_frames)
