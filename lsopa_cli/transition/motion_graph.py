"""A small motion graph over A, B (and a library's clips): long transitions made of real frames.

A long gap filled by one curve has nothing to do for seconds: the body stands still in the
middle (issue 16). Here the gap is filled, as in Kovar, Gleicher and Pighin's motion graphs
(2002), with segments of the clips' own frames, joined where two frames look alike. The frames
are A's end and B's start as far as the model's context windows reach (``Gap.context_s``, from
``init.context_a/b``: 2 s by default), the motion next to the cut, and a library's clips:

1. Every clip is resampled to ``GraphParams.graph_fps``. A frame's feature is its joint
   positions over a short window (``window``, in graph frames) in the frame's own heading frame
   with the origin under its root: the 2-D alignment (heading and planar position) is made at
   the window's centre, so all distances are Euclidean and one matrix product gives them all.
   The distance of two frames is the RMS over the window's joint positions (cm).
2. Edges: a clip's next frame (free), and a jump "after frame u play frame v" where u's next
   frame looks like v (``jump_max_cm``), the ``jumps_per_frame`` closest per frame, none into
   the few frames around the natural next one (``min_loop_s``: that is a stutter, not a loop).
3. The path: exactly T graph frames from A's last frame to B's first, by dynamic programming
   over (frame, step). Its cost is the jumps' distances plus ``jump_cm`` a jump, plus how far
   each frame's root velocity (planar, in its heading frame, and yaw rate) lies from the blend's
   root rule at that step (transition.gap.place_b): a path that walks on while the rule brings
   the body to rest would have to glide back. Where no chain of jumps joins A to B, one bridge
   of ``bridge_s`` made by the short-gap method joins the best forward part (from A) to the best
   backward part (into B), at a cost of ``bridge_cm`` plus its end poses' distance.
4. The frames: segments are placed rigidly (turned about the vertical, moved on the ground) so
   the root path is continuous; at a jump the pose offset (each joint's rotation, the root's
   height) decays over ``blend_s`` with a smoothstep (inertialization): position and velocity
   carry on from the frame left. The arrival on B's placed first frame is made exactly: a pure
   graph path spreads what its root misses (planar position, heading) smoothly over the whole
   transition and blends the pose into B's over ``blend_s``; a bridged path places its
   backward part on B and lets the bridge absorb the difference.

Everything is pure numpy: a Gap in, [K] frames out (None where no path exists).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..motion_ops import heading, sample, smooth_sample, smoothstep, yaw_matrix
from ..skeleton import global_transforms
from .rotations import exp, log


@dataclass(frozen=True)
class GraphParams:
    """The motion graph's constants, each with the reason for its value."""

    # Transitions at least this long (seconds between A's last and B's first frame) are made by
    # the graph. Measured on the pairs suite (bench/bench_long_transitions.py, 14 pairs): at
    # 1.03 s (N' 30) the short-gap curve never stands still (longest 0.02 s) and skates less
    # (mean 0.052 cm/frame against the graph's 0.063); at 1.53 s (N' 45) the curve's rest pose
    # stands up to 0.33 s and fails one limit, the graph stands 0 s and passes all 14.
    min_gap_s: float = 1.25
    # Graph rate: mocap poses change little in 1/30 s, and 30 Hz keeps a library of thousands
    # of frames small enough to compare every frame with every other.
    graph_fps: float = 30.0
    # Window offsets (graph frames) of a frame's feature: +-2 frames (67 ms) see the velocity.
    window: tuple = (-2, 0, 2)
    # A jump only where the windows differ by under this RMS (cm): similar-looking frames of
    # one motion differ by 2-5 cm; a pose an animator would call different by over 10.
    jump_max_cm: float = 8.0
    # Fixed cost of a jump (cm of pose difference): prefers long runs of real frames.
    jump_cm: float = 3.0
    # Jump targets kept per frame (the closest): enough choice, small DP.
    jumps_per_frame: int = 8
    # No jump into the frames this close to the natural next one (a stutter, not a loop).
    min_loop_s: float = 0.3
    # Inertialization: a join's offset decays over this long (long enough to hide a 5 cm
    # mismatch at walking speed, short enough not to blur a step).
    blend_s: float = 0.25
    # A bridge (the short-gap method between two unrelated poses) lasts this long: the
    # continuation curve is made for gaps up to 1 s and measured best around half a second.
    bridge_s: float = 0.6
    # Cost of a bridge (cm): a made-up half-second is worth several jumps of real motion.
    bridge_cm: float = 25.0
    # ... plus this share of the RMS distance between the poses it joins.
    bridge_distance_weight: float = 0.5
    # Root velocity mismatch against the root rule, cm per graph frame, weight 1: a path's
    # summed mismatch bounds what the root must glide to arrive where the rule puts B.
    root_weight: float = 1.0
    # Yaw-rate mismatch as cm at this radius (a body's arm span): 1 rad off is 50 cm of glide.
    yaw_radius_cm: float = 50.0
    # Path ends considered per step for a bridge (the cheapest so far).
    bridge_candidates: int = 24
    # A frame whose mean joint speed is under this share of the figure's height per second
    # stands still (the measure) ...
    still_fraction: float = 0.03
    # ... and costs this much (cm a graph frame): 1.5 s of standing costs as much as a bridge
    # and a half, so a path stands only where moving costs more (the clips stand still too).
    still_cm: float = 0.8
    # What the path's root misses of B's placement is spread along the distance the root
    # travels, and this share along time: most of it is hidden in the body's own travel, a
    # standing path still gets some (else a path that never moves could not arrive).
    spread_floor: float = 0.2


PARAMS = GraphParams()


@dataclass
class GraphClips:
    """Clips at the graph rate (same skeleton topology as A; root in A's file units), their
    features, and optionally jumps between them found beforehand (a library's, cached)."""

    rotations: list = field(default_factory=list)     # [F_i, J, 3, 3]
    roots: list = field(default_factory=list)         # [F_i, 3]
    features: list = field(default_factory=list)      # [F_i, D] (cm)
    velocities: list = field(default_factory=list)    # [F_i, 3]: planar local velocity (cm/s), yaw rate (rad/s)
    jumps: tuple | None = None                        # (targets [N, M], costs [N, M]) within these clips


# --- features ------------------------------------------------------------------------------------

def frame_features(skeleton, rotations, root, fps: float, params: GraphParams = PARAMS):
    """(features [F, D] in cm, velocities [F, 4]) of one clip: the window's joint positions in each
    frame's heading frame about its planar root position, and the root's planar velocity in that
    frame (cm/s, x and z), its yaw rate (rad/s) and the mean joint speed (cm/s, root included)."""
    p = global_transforms(skeleton, rotations, root)[1] * skeleton.unit_cm        # [F, J, 3]
    n = len(p)
    psi = np.unwrap(heading(rotations[:, 0]))
    turn = np.swapaxes(yaw_matrix(psi), -1, -2)                                     # world -> local
    origin = p[:, 0].copy()
    origin[:, 1] = 0.0
    parts = []
    # Past a clip's ends the window is extrapolated at the end frame's velocity: a clipped
    # window would make every last frame look like a stop and match nothing.
    v_first, v_last = (p[1] - p[0], p[-1] - p[-2]) if n > 1 else (0 * p[0], 0 * p[0])
    for off in params.window:
        raw = np.arange(n) + off
        idx = np.clip(raw, 0, n - 1)
        q = p[idx] + np.minimum(raw, 0)[:, None, None] * v_first + np.maximum(raw - (n - 1), 0)[:, None, None] * v_last
        parts.append(np.einsum("fab,fjb->fja", turn, q - origin[:, None]).reshape(n, -1))
    feats = np.concatenate(parts, axis=1) / np.sqrt(len(params.window) * p.shape[1])
    step = np.gradient(p[:, 0], axis=0) if n > 1 else np.zeros((n, 3))
    local = np.einsum("fab,fb->fa", turn, step) * fps
    yaw = (np.gradient(psi) if n > 1 else np.zeros(n)) * fps
    speed = (np.linalg.norm(np.gradient(p, axis=0), axis=-1).mean(-1) if n > 1 else np.zeros(n)) * fps
    return feats.astype(np.float64), np.stack([local[:, 0], local[:, 2], yaw, speed], axis=1)


def _sqdist(x, y):
    """Squared Euclidean distances [len(x), len(y)] (clipped at 0)."""
    d = (x * x).sum(1)[:, None] + (y * y).sum(1)[None] - 2.0 * (x @ y.T)
    return np.maximum(d, 0.0)


def find_jumps(feats, clip_of, frame_of, last_of, fps, rows, params: GraphParams = PARAMS, cols=None):
    """The best jumps from each node u in `rows` to nodes in `cols` (default all): targets
    [len(rows), M] (-1 where none) and costs (RMS cm, inf where none). A jump u -> v compares u's
    next frame with v; from a clip's last frame (no next) u itself with v's previous frame."""
    n = len(feats)
    cols = np.arange(n) if cols is None else np.asarray(cols)
    m = params.jumps_per_frame
    loop = int(round(params.min_loop_s * fps))
    out_v = np.full((len(rows), m), -1, dtype=np.int64)
    out_c = np.full((len(rows), m), np.inf)
    has_prev = frame_of[cols] > 0
    chunk = 512
    for s in range(0, len(rows), chunk):
        r = np.asarray(rows[s:s + chunk])
        has_next = frame_of[r] < last_of[r]
        src = np.where(has_next, r + 1, r)
        d_next = np.sqrt(_sqdist(feats[src], feats[cols]))
        d_prev = np.sqrt(_sqdist(feats[r], feats[np.maximum(cols - 1, 0)]))
        d = np.where(has_next[:, None], d_next, np.where(has_prev[None], d_prev, np.inf))
        same = clip_of[r][:, None] == clip_of[cols][None]
        near = np.abs(frame_of[cols][None] - (frame_of[r] + 1)[:, None]) < loop
        d[same & near] = np.inf
        d[d > params.jump_max_cm] = np.inf
        k = min(m, d.shape[1])
        best = np.argpartition(d, k - 1, axis=1)[:, :k]
        cost = np.take_along_axis(d, best, 1)
        order = np.argsort(cost, axis=1, kind="stable")
        best, cost = np.take_along_axis(best, order, 1), np.take_along_axis(cost, order, 1)
        out_v[s:s + len(r), :k] = np.where(np.isfinite(cost), cols[best], -1)
        out_c[s:s + len(r), :k] = cost
    return out_v, out_c


def _merge_jumps(v1, c1, v2, c2, m):
    v, c = np.concatenate([v1, v2], 1), np.concatenate([c1, c2], 1)
    order = np.argsort(c, axis=1, kind="stable")[:, :m]
    return np.take_along_axis(v, order, 1), np.take_along_axis(c, order, 1)


def figure_height_cm(skeleton) -> float:
    """Top joint minus bottom joint of the skeleton's rest pose (cm)."""
    rest = global_transforms(skeleton, np.eye(3)[None, None].repeat(skeleton.n_joints, 1), np.zeros((1, 3)))[1][0]
    return float(np.ptp(rest[:, 1]) * skeleton.unit_cm)


# --- the gap's clips at the graph rate -----------------------------------------------------------

def _at_rate(rot, root, fps, rate, from_end: bool):
    """A clip resampled to `rate`, keeping its last (from_end) or first frame exactly."""
    dur = (len(rot) - 1) / fps
    n = int(np.floor(dur * rate + 1e-9)) + 1
    t = np.arange(n) / rate
    t = dur - t[::-1] if from_end else t
    return sample(rot, root, fps, t)


def _rule_velocity(gap, steps: int, rate: float):
    """The root rule's local planar velocity (cm/s) and yaw rate (rad/s) at graph steps 1..steps."""
    k = gap.n_frames
    path = getattr(gap, "path", None)
    if path is None or gap.headings is None:
        s = np.linspace(0.0, 1.0, k + 2)[:, None]
        path = (1 - s) * gap.a_root[-1] + s * gap.b_root[0]
        h0, h1 = heading(gap.a_rotations[-1, 0]), heading(gap.b_rotations[0, 0])
        psi = h0 + s[:, 0] * np.angle(np.exp(1j * (h1 - h0)))
    else:
        psi = np.unwrap(gap.headings)
    t_src = np.arange(k + 2) / gap.fps
    t = np.arange(1, steps + 1) / rate * (t_src[-1] / ((steps + 1) / rate))
    vel = np.gradient(path, t_src, axis=0) * gap.skeleton.unit_cm
    yaw = np.gradient(psi, t_src)
    ps = np.interp(t, t_src, psi)
    v = np.stack([np.interp(t, t_src, vel[:, i]) for i in range(3)], 1)
    local = np.einsum("fab,fb->fa", np.swapaxes(yaw_matrix(ps), -1, -2), v)
    return np.stack([local[:, 0], local[:, 2], np.interp(t, t_src, yaw)], axis=1)


@dataclass
class _Graph:
    rot: np.ndarray      # [N, J, 3, 3] every node's local rotations
    root: np.ndarray     # [N, 3]
    feats: np.ndarray
    vel: np.ndarray
    clip_of: np.ndarray
    frame_of: np.ndarray
    last_of: np.ndarray  # last frame of the node's clip
    jv: np.ndarray       # [N, M] jump targets
    jc: np.ndarray       # [N, M] jump costs (cm)
    a_last: int
    b_first: int
    unit_cm: float = 1.0
    height_cm: float = 170.0


def build_graph(gap, library: GraphClips | None = None, params: GraphParams = PARAMS) -> _Graph:
    rate, sk = params.graph_fps, gap.skeleton
    a_rot, a_root, b_rot, b_root = gap.a_rotations, gap.a_root, gap.b_rotations, gap.b_root
    if gap.context_s is not None:
        # The motion next to the cut, as the model sees it: what a take did a minute before
        # its end (another exercise, another dance figure) is a pose the animator did not cut to.
        na, nb = (max(2, int(round(s * gap.fps))) for s in gap.context_s)
        a_rot, a_root, b_rot, b_root = a_rot[-na:], a_root[-na:], b_rot[:nb], b_root[:nb]
    a = _at_rate(a_rot, a_root, gap.fps, rate, from_end=True)
    b = _at_rate(b_rot, b_root, gap.fps, rate, from_end=False)
    clips = [a, b]
    feats = [frame_features(sk, *c, rate, params) for c in clips]
    n_own = len(a[0]) + len(b[0])
    if library is not None:
        clips += list(zip(library.rotations, library.roots))
        feats += list(zip(library.features, library.velocities))
    sizes = [len(c[0]) for c in clips]
    clip_of = np.repeat(np.arange(len(clips)), sizes)
    frame_of = np.concatenate([np.arange(s) for s in sizes])
    last_of = np.repeat(np.array(sizes) - 1, sizes)
    F = np.concatenate([f for f, _ in feats])
    g = _Graph(np.concatenate([c[0] for c in clips]), np.concatenate([c[1] for c in clips]), F,
               np.concatenate([v for _, v in feats]), clip_of, frame_of, last_of, None, None,
               len(a[0]) - 1, len(a[0]), sk.unit_cm, figure_height_cm(sk))
    n = len(F)
    args = (F, clip_of, frame_of, last_of, rate)
    own = np.arange(n_own)
    jv, jc = find_jumps(*args, own, params)
    if n > n_own:
        lib = np.arange(n_own, n)
        if library.jumps is not None:
            lv, lc = library.jumps
            lv = np.where(lv >= 0, lv + n_own, -1)
        else:
            lv, lc = find_jumps(*args, lib, params, cols=lib)
        lv2, lc2 = find_jumps(*args, lib, params, cols=own)
        lv, lc = _merge_jumps(lv, lc, lv2, lc2, params.jumps_per_frame)
        jv, jc = np.concatenate([jv, lv]), np.concatenate([jc, lc])
    g.jv, g.jc = jv, jc
    return g


# --- the path ------------------------------------------------------------------------------------

def _step_costs(g: _Graph, rule: np.ndarray, params: GraphParams):
    """[T, N] cost of every node at every step (cm per graph frame): its root velocity's mismatch
    against the root rule's, and standing still."""
    dt = 1.0 / params.graph_fps
    dv = np.linalg.norm(g.vel[None, :, :2] - rule[:, None, :2], axis=-1)
    dw = np.abs(g.vel[None, :, 2] - rule[:, None, 2]) * params.yaw_radius_cm
    still = (g.vel[:, 3] < params.still_fraction * g.height_cm) * params.still_cm
    return params.root_weight * (dv + dw) * dt + still[None]


def _bridge_costs(g: _Graph, us, succ, params):
    """[len(us), N] cost of a bridge from each of the nodes us to every node."""
    d = np.sqrt(_sqdist(g.feats[succ[us]], g.feats))
    return params.bridge_cm + params.bridge_distance_weight * d


def find_path(g: _Graph, steps: int, rule: np.ndarray, bridge_steps: int, params: GraphParams = PARAMS):
    """The cheapest way to fill `steps` graph frames from A's last frame to B's first: nodes
    [steps] (-1 on bridge frames) and the total cost, or None. Dynamic programming over steps:
    f[t, v] is the cheapest path whose t-th frame is node v; a frame follows the one before by
    its clip's next frame, by a jump, or after a bridge of `bridge_steps` frames from one of the
    `bridge_candidates` cheapest frames `bridge_steps` + 1 steps earlier."""
    n = len(g.feats)
    costs = _step_costs(g, rule, params)
    has_next = g.frame_of < g.last_of
    succ = np.where(has_next, np.arange(n) + 1, np.arange(n))
    start = np.sqrt(_sqdist(g.feats[[g.a_last]], g.feats[np.maximum(np.arange(n) - 1, 0)]))[0]
    start[g.frame_of == 0] = np.inf
    start[start > params.jump_max_cm] = np.inf
    end = np.sqrt(_sqdist(g.feats[succ], g.feats[[g.b_first]]))[:, 0]
    # Playing B's first frames and jumping back to its first is a stutter, not an entry.
    end[(g.clip_of == g.clip_of[g.b_first]) & (g.frame_of < int(round(params.min_loop_s * params.graph_fps)))] = np.inf
    end[end > params.jump_max_cm] = np.inf
    f = np.full((steps + 2, n), np.inf)
    back = np.full((steps + 2, n), -1, dtype=np.int64)
    bridged = np.zeros((steps + 2, n), dtype=bool)
    f[0, g.a_last] = 0.0
    nat = np.flatnonzero(has_next)
    src = np.repeat(np.arange(n), g.jv.shape[1])
    dst, cst = g.jv.ravel(), g.jc.ravel() + params.jump_cm
    ok = dst >= 0
    src, dst, cst = src[ok], dst[ok], cst[ok]
    kc = params.bridge_candidates
    for t in range(1, steps + 2):
        cand = np.full(n, np.inf)
        arg = np.full(n, -1, dtype=np.int64)
        via = np.zeros(n, dtype=bool)
        prev = f[t - 1]
        if t == 1:
            cand, arg = start + params.jump_cm, np.full(n, g.a_last)
        else:
            cand[nat + 1], arg[nat + 1] = prev[nat], nat
            vals = prev[src] + cst
            live = np.isfinite(vals)
            s_, d_, v_ = src[live], dst[live], vals[live]
            if len(v_):
                order = np.lexsort((v_, d_))
                d_s, first = np.unique(d_[order], return_index=True)
                best_v, best_s = v_[order][first], s_[order][first]
                better = best_v < cand[d_s]
                cand[d_s[better]], arg[d_s[better]] = best_v[better], best_s[better]
        t0 = t - bridge_steps - 1
        if bridge_steps > 0 and t0 >= 0:
            us = np.array([g.a_last]) if t0 == 0 else np.argsort(f[t0], kind="stable")[:kc]
            us = us[np.isfinite(f[t0][us])]
            if len(us):
                total = f[t0][us][:, None] + _bridge_costs(g, us, succ, params)
                i = np.argmin(total, axis=0)
                best = total[i, np.arange(n)]
                better = best < cand
                cand[better], arg[better], via[better] = best[better], us[i[better]], True
        if t == steps + 1:          # the frame after the last is B's first: only it may be reached
            into_b = prev + end + params.jump_cm
            u = int(np.argmin(into_b))
            keep = cand[g.b_first] if via[g.b_first] else np.inf
            cand = np.full(n, np.inf)
            if into_b[u] <= keep:
                cand[g.b_first], arg[g.b_first], via[g.b_first] = into_b[u], u, False
            else:
                cand[g.b_first] = keep
            f[t], back[t], bridged[t] = cand, arg, via
            break
        f[t], back[t], bridged[t] = cand + costs[t - 1], arg, via
    total = float(f[steps + 1, g.b_first])
    if not np.isfinite(total):
        return None
    nodes = np.full(steps + 2, -1, dtype=np.int64)
    t, v = steps + 1, g.b_first
    while t > 0:
        nodes[t] = v
        u = back[t][v]
        t = t - bridge_steps - 1 if bridged[t][v] else t - 1
        v = u
    return nodes[1:-1], total


# --- frames from the path ------------------------------------------------------------------------

def _successor(g: _Graph, u: int):
    """(local rotations [J, 3, 3], root [3]) of the frame after node u in its clip, extrapolated
    one frame from the two before where u is its clip's last."""
    if g.frame_of[u] < g.last_of[u]:
        return g.rot[u + 1], g.root[u + 1]
    if g.frame_of[u] == 0:
        return g.rot[u], g.root[u]
    step = np.swapaxes(g.rot[u - 1], -1, -2) @ g.rot[u]
    return g.rot[u] @ step, 2 * g.root[u] - g.root[u - 1]


def _placed(rot, root, place):
    """One frame [J, 3, 3], [3] or a run [n, J, 3, 3], [n, 3] placed by (yaw, from, to): turned
    about the vertical through `from` and moved on the ground onto `to` (heights kept)."""
    yaw, frm, to = place
    turn = yaw_matrix(yaw)
    r = rot.copy()
    r[..., 0, :, :] = turn @ rot[..., 0, :, :]
    p = (root - frm) @ turn.T
    p[..., 1] = root[..., 1]
    p[..., 0] += to[0]
    p[..., 2] += to[2]
    return r, p


def _placement(src_rot, src_root, dst_rot, dst_root):
    """The rigid placement taking dst's heading and planar position onto src's."""
    return (float(heading(src_rot[0]) - heading(dst_rot[0])), np.array(dst_root, float), np.array(src_root, float))


IDENTITY = (0.0, np.zeros(3), np.zeros(3))


def _play(g: _Graph, nodes, before, nb, place=None):
    """Frames [len(nodes)] of a run of nodes, placed rigidly segment by segment so the root path
    is continuous; at each jump u -> v the pose offset between u's natural successor and v
    (each joint's rotation, the root's height) decays over nb frames (inertialization). The
    first node follows `before` (rot, root: its predecessor is aligned on it), or, with None,
    stays placed by `place` (where its clip has it, by default). Returns (rotations, root, the
    run's successor frame)."""
    n = len(nodes)
    j = g.rot.shape[1]
    out_r, out_p = np.empty((n, j, 3, 3)), np.empty((n, 3))
    off_rot, off_y, since = np.zeros((j, 3)), 0.0, nb

    def apply(raw_r, raw_p, k):
        w = 1.0 - smoothstep(k / nb)
        p = np.array(raw_p, float)
        p[1] += off_y * w
        return exp(off_rot * w) @ raw_r, p

    def offset(src, raw):
        return log(src[0] @ np.swapaxes(raw[0], -1, -2)), float(src[1][1] - raw[1][1])

    v0 = int(nodes[0])
    if before is None:
        place = IDENTITY if place is None else place
    else:
        ref = v0 - 1 if g.frame_of[v0] > 0 else v0
        place = _placement(before[0], before[1], g.rot[ref], g.root[ref])
        off_rot, off_y = offset(before, _placed(g.rot[ref], g.root[ref], place))
        since = 0 if ref == v0 else 1
    out_r[0], out_p[0] = apply(*_placed(g.rot[v0], g.root[v0], place), since)
    for i in range(1, n):
        u, v = int(nodes[i - 1]), int(nodes[i])
        if v == u + 1 and g.clip_of[v] == g.clip_of[u]:
            since += 1
            raw = _placed(g.rot[v], g.root[v], place)
        else:
            s_raw = _placed(*_successor(g, u), place)
            src = apply(*s_raw, since + 1)
            place = _placement(s_raw[0], s_raw[1], g.rot[v], g.root[v])
            raw = _placed(g.rot[v], g.root[v], place)
            off_rot, off_y = offset(src, raw)
            since = 0
        out_r[i], out_p[i] = apply(*raw, since)
    succ = apply(*_placed(*_successor(g, int(nodes[-1])), place), since + 1)
    return out_r, out_p, succ


def _after_bridge(g: _Graph, prev, u, v, bridge_steps, rate):
    """Where node v goes after a bridge from the frame prev (rot, root; node u, -1 for A's last
    frame): turned from prev's heading and moved ahead of it by the two ends' mean yaw rate and
    planar velocity over the bridge. A bridge between a body turning and one that is not then
    turns as the ends do, at a rate easing from one to the other; placed at prev's heading, it
    would turn on with the first end and have to turn back. From A's last frame the planar
    velocity stays v's alone, as before this rule (A's in the mean skated more on both pairs
    suites), and the yaw rate is the two ends' mean like any other."""
    end = g.vel[u, :3] if u >= 0 else np.r_[g.vel[v, :2], g.vel[g.a_last, 2]]
    vel = 0.5 * (end + g.vel[v, :3])
    seconds = (bridge_steps + 1) / rate
    psi = float(heading(prev[0][0]))
    turn = vel[2] * seconds
    ahead = yaw_matrix(psi + 0.5 * turn) @ np.array([vel[0], 0.0, vel[1]]) * seconds
    yaw, frm, to = _placement(prev[0], prev[1] + ahead / g.unit_cm, g.rot[v], g.root[v])
    return yaw + turn, frm, to


def _spread(rot, pos, hole, miss_xz, dpsi, upto: int, floor: float):
    """Turn and shift frames 1..upto of a sequence [A's last, frames..., arrival] smoothly (0 at
    A's last, all of it at `upto`) by heading dpsi and planar miss: every planar step is turned
    by its share of the turn, and the miss added by the same share (hole frames are refilled
    later). The share grows with the distance the root has travelled (and by `floor` with time):
    a correction made while the body moves is hidden in its steps, one made while it stands
    slides its planted feet."""
    n = len(pos)
    p = pos.copy()
    idx = np.flatnonzero(~hole)
    for c in (0, 2):
        p[:, c] = np.interp(np.arange(n), idx, pos[idx, c])
    travel = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p[:, [0, 2]], axis=0), axis=1))])
    time = np.arange(n) / upto
    u = time if travel[upto] <= 0 else (1 - floor) * travel / travel[upto] + floor * time
    w = smoothstep(u)
    steps = np.einsum("fab,fb->fa", yaw_matrix(w[1:] * dpsi), np.diff(p, axis=0))
    q = p[0] + np.concatenate([np.zeros((1, 3)), np.cumsum(steps, axis=0)])
    q[:, 0] += w * miss_xz[0]
    q[:, 2] += w * miss_xz[1]
    q[:, 1] = pos[:, 1]
    r = rot.copy()
    r[:, 0] = yaw_matrix(w * dpsi) @ rot[:, 0]
    return r, q


def _hole_and_run(hole: np.ndarray, i: int) -> tuple[int, int]:
    """(j, e) for the hole starting at node i: its last node j, and e, the end of the run of real
    nodes after it (the next hole's first node, or the last node)."""
    j = i
    while hole[j + 1]:
        j += 1
    e = j + 1
    while e < len(hole) - 1 and not hole[e]:
        e += 1
    return j, e


def fill(gap, short_fill, library: GraphClips | None = None, params: GraphParams = PARAMS):
    """Rotations [K, J, 3, 3] and root positions [K, 3] of the gap's frames made of the clips'
    own motion, or None where the graph finds no path. `short_fill(gap)` is the short-gap method
    the bridges are made with."""
    from .gap import Gap

    rate = params.graph_fps
    k = gap.n_frames
    steps = max(int(round((k + 1) * rate / gap.fps)) - 1, 1)
    bridge = int(round(params.bridge_s * rate))
    nb = max(2, int(round(params.blend_s * rate)))
    if steps < 2 * nb:
        return None
    g = build_graph(gap, library, params)
    rule = _rule_velocity(gap, steps, rate)
    found = find_path(g, steps, rule, bridge, params)
    if found is None:
        return None
    nodes = np.concatenate([[g.a_last], found[0], [g.b_first]])      # [A's last, path, B's first]
    hole = nodes < 0
    n = len(nodes)
    rot = np.repeat(g.rot[g.a_last][None], n, 0)
    pos = np.repeat(g.root[g.a_last][None], n, 0)
    rot[-1], pos[-1] = g.rot[g.b_first], g.root[g.b_first]
    # Runs of real frames between the holes (bridges), played in order.
    runs, i = [], 1
    while i < n - 1:
        if hole[i]:
            i += 1
            continue
        j = i
        while j + 1 < n - 1 and not hole[j + 1]:
            j += 1
        runs.append((i, j))
        i = j + 1
    succ = None
    for i, j in runs:
        if hole[i - 1]:
            u = int(nodes[i - 1 - bridge]) if i - 1 - bridge > 0 else -1
            place = _after_bridge(g, (rot[i - 1 - bridge], pos[i - 1 - bridge]), u, int(nodes[i]), bridge, rate)
            r, p, succ = _play(g, nodes[i:j + 1], None, nb, place)
        else:
            r, p, succ = _play(g, nodes[i:j + 1], (rot[i - 1], pos[i - 1]), nb)
        rot[i:j + 1], pos[i:j + 1] = r, p
    # Arrival: where the path would put B's first frame, against where the root rule put it.
    last = runs[-1][1] if runs else 0
    if hole[-2]:
        u = int(nodes[last]) if last > 0 else -1
        est = _placed(g.rot[g.b_first], g.root[g.b_first],
                      _after_bridge(g, (rot[last], pos[last]), u, g.b_first, bridge, rate))
        upto = last if last > 0 else 1
    else:
        est, upto = succ, n - 1
    dpsi = float(np.angle(np.exp(1j * (heading(rot[-1, 0]) - heading(est[0][0])))))
    # The arrival estimate turned with the run (about A's last frame's root) and shifted.
    rr, pp = _spread(np.concatenate([rot[:-1], est[0][None]]), np.concatenate([pos[:-1], est[1][None]]),
                     np.concatenate([hole[:-1], [False]]), np.zeros(2), dpsi, upto if hole[-2] else n - 1,
                     params.spread_floor)
    arrive = pp[upto] if hole[-2] else pp[-1]
    miss = (pos[-1] - arrive)[[0, 2]]
    rr, pp = _spread(np.concatenate([rot[:-1], est[0][None]]), np.concatenate([pos[:-1], est[1][None]]),
                     np.concatenate([hole[:-1], [False]]), miss, dpsi, upto if hole[-2] else n - 1,
                     params.spread_floor)
    rot[:-1], pos[:-1] = rr[:-1], pp[:-1]
    if not hole[-2]:
        # Blend the pose (joints, the root's tilt and height) into B's first frame.
        s_rot = rr[-1]
        m = min(nb, runs[-1][1] - runs[-1][0] + 1)
        off = log(rot[-1] @ np.swapaxes(s_rot, -1, -2))
        off_y = float(pos[-1, 1] - pp[-1, 1])
        w = smoothstep((np.arange(m) + 1.0) / m)
        sl = slice(n - 1 - m, n - 1)
        rot[sl] = exp(off[None] * w[:, None, None]) @ rot[sl]
        pos[sl, 1] += w * off_y
    # Bridges: the short-gap method between the frames around each hole.
    i = 1
    while i < n - 1:
        if not hole[i]:
            i += 1
            continue
        j, e = _hole_and_run(hole, i)
        # A run of real frames too short to give the short-gap method B's side (its end
        # velocities need 3 frames) between two holes is bridged with them.
        while e < n - 1 and e - (j + 1) < 3:
            hole[j + 1:e] = True
            j, e = _hole_and_run(hole, e)
        hist_r = np.concatenate([g.rot[:g.a_last], rot[:i]])
        hist_p = np.concatenate([g.root[:g.a_last], pos[:i]])
        fut_r, fut_p = rot[j + 1:e], pos[j + 1:e]
        if e == n - 1:
            b_end = g.b_first + int((g.clip_of == g.clip_of[g.b_first]).sum())
            fut_r = np.concatenate([fut_r, g.rot[g.b_first:b_end]])
            fut_p = np.concatenate([fut_p, g.root[g.b_first:b_end]])
        fut_r, fut_p = fut_r[:int(2 * rate) + 1], fut_p[:int(2 * rate) + 1]
        sub = Gap(gap.skeleton, hist_r, hist_p, fut_r, fut_p, j - i + 1, rate)
        rot[i:j + 1], pos[i:j + 1] = short_fill(sub)
        i = j + 1
    t = np.arange(1, k + 1) / (k + 1) * (n - 1) / rate
    return smooth_sample(rot, pos, rate, t)
