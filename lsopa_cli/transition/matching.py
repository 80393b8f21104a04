"""How well a frame of one clip continues into a frame of another: the matching cost.

Pure numpy, no I/O. ``match_cost(pos_a, pos_b, fps)`` compares every frame of a window of A
with every frame of a window of B (global joint positions in cm, the same joints in the same
order) and returns the cost matrix [Fa, Fb] in cm. For frames i of A and j of B:

* pose: B's frame is first turned about the vertical and moved on the ground onto A's (the 2-D
  rigid alignment of the two point clouds that minimises the squared distance, Kovar, Gleicher
  and Pighin 2002, in closed form), then the RMS over joints of the remaining distance (cm);
* velocity: the RMS over joints of the difference of the joint velocities (cm/s, B's turned by
  the same alignment), times ``velocity_s``;
* contacts (when both windows' foot contacts are given): ``contact_cm`` times the fraction of
  the feet planted in one frame and in the air in the other.

Both the blend's exit/entry search (transition.search) and a motion graph can use it: the
cost is symmetric in what it measures, and the aligning turn and shift are returned by
``alignment`` when a caller needs to place B.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MatchParams:
    # A velocity mismatch counts as the position mismatch it makes over one model frame at
    # 30 fps (the same weight as continuation's MATCH_VELOCITY_S): a pose that matches but moves
    # the other way soon no longer does.
    velocity_s: float = 1 / 30
    # A foot planted against one in the air costs what a swinging foot is off the ground (the
    # ankle peaks 13-20 cm above its plant in the CMU walks, finishing.contacts): a join there
    # makes the foot skate or pop.
    contact_cm: float = 15.0


MATCH = MatchParams()


def _planar(p):
    """Planar coordinates (x, z) of positions [..., 3] as complex numbers; y is up."""
    return p[..., 0] + 1j * p[..., 2]


def velocities(pos, fps: float):
    """Joint velocities [F, J, 3] (units/s) of positions [F, J, 3]: central differences, one-sided
    at the window's ends (a clip's last frame has no future)."""
    return np.gradient(pos, axis=0) * fps if len(pos) > 1 else np.zeros_like(pos)


def alignment(pos_a, pos_b):
    """The turn about the vertical [Fa, Fb] (unit complex numbers: multiply B's planar
    coordinates, centred, by it) that best lays each frame of B onto each frame of A."""
    a = _planar(pos_a) - _planar(pos_a).mean(-1, keepdims=True)       # [Fa, J]
    b = _planar(pos_b) - _planar(pos_b).mean(-1, keepdims=True)       # [Fb, J]
    s = a @ np.conj(b).T                                              # [Fa, Fb] sum_k a_ik conj(b_jk)
    mag = np.abs(s)
    return np.where(mag > 1e-12, s / np.where(mag > 1e-12, mag, 1.0), 1.0 + 0j)


def pose_distance(pos_a, pos_b):
    """[Fa, Fb]: RMS over joints (cm, or the positions' unit) of the distance between A's frame i
    and B's frame j after B's is laid onto A's by the 2-D alignment (heights as they are)."""
    pos_a, pos_b = np.asarray(pos_a, float), np.asarray(pos_b, float)
    # sum_k |a - t b|^2 = |a|^2 + |b|^2 - 2 Re(conj(t) sum a conj(b)) in the plane, which at the
    # best t is |a|^2 + |b|^2 - 2 |sum a conj(b)|; plus the heights' difference.
    a = _planar(pos_a) - _planar(pos_a).mean(-1, keepdims=True)
    b = _planar(pos_b) - _planar(pos_b).mean(-1, keepdims=True)
    ya, yb = pos_a[..., 1], pos_b[..., 1]
    sq = ((np.abs(a) ** 2).sum(-1)[:, None] + (np.abs(b) ** 2).sum(-1)[None] - 2 * np.abs(a @ np.conj(b).T)
          + (ya ** 2).sum(-1)[:, None] + (yb ** 2).sum(-1)[None] - 2 * ya @ yb.T)
    return np.sqrt(np.maximum(sq, 0.0) / pos_a.shape[1])


def match_cost(pos_a, pos_b, fps: float, contacts_a=None, contacts_b=None, params: MatchParams = MATCH,
               gap_s: float = 0.0):
    """Cost matrix [Fa, Fb] (cm) of leaving A at frame i and entering B at frame j, from global
    joint positions pos_a [Fa, J, 3], pos_b [Fb, J, 3] in cm at `fps`, and optionally each
    frame's foot contacts [Fa, L], [Fb, L] (bool). See the module docstring.

    gap_s > 0: the exit and the entry are to be gap_s seconds apart (a blend's transition). Then
    the poses compared are A's carried on and B's run back, each along its own joint velocities,
    for half of it: where they meet. Two frames of one cycle in the same phase match at gap_s = 0
    but not across a gap, which a transition between them would have to fill by going round the
    cycle; the frames either side of a cut out of one take do."""
    pos_a, pos_b = np.asarray(pos_a, float), np.asarray(pos_b, float)
    n_j = pos_a.shape[1]
    va, vb = velocities(pos_a, fps), velocities(pos_b, fps)
    if gap_s > 0:
        pos_a, pos_b = pos_a + 0.5 * gap_s * va, pos_b - 0.5 * gap_s * vb
    turn = alignment(pos_a, pos_b)
    pose = pose_distance(pos_a, pos_b)
    # Velocity: B's planar velocities turned by the same t.
    pa, pb = _planar(va), _planar(vb)
    vcross = np.real(np.conj(turn) * (pa @ np.conj(pb).T))            # Re(conj(t) sum va conj(vb))
    wy_a, wy_b = va[..., 1], vb[..., 1]
    vsq = ((np.abs(pa) ** 2).sum(-1)[:, None] + (np.abs(pb) ** 2).sum(-1)[None] - 2 * vcross
           + (wy_a ** 2).sum(-1)[:, None] + (wy_b ** 2).sum(-1)[None] - 2 * wy_a @ wy_b.T)
    cost = pose + params.velocity_s * np.sqrt(np.maximum(vsq, 0.0) / n_j)
    if contacts_a is not None and contacts_b is not None:
        ca, cb = np.asarray(contacts_a, float), np.asarray(contacts_b, float)
        if ca.shape[1] and ca.shape[1] == cb.shape[1]:
            differ = ca @ (1 - cb).T + (1 - ca) @ cb.T                 # feet whose states differ
            cost = cost + params.contact_cm * differ / ca.shape[1]
    return cost
