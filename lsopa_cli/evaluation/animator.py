"""The animator's measures of a transition: what a person who keeps or rejects it looks at.

Each compares the transition with the clips next to it (A's last and B's first `window_s`
seconds, "the windows"), so one figure means the same on a walk and on a dance. Inputs are global
joint positions in cm ([F, J, 3], +Y up, joint 0 the root) of the whole output: A = frames before
`t0`, the transition = frames t0..t1-1, B = frames from `t1`. Definitions (docs/measures.md has
them for the user):

* :func:`novelty_ratio` -- invented poses: the farthest the transition's pose gets from every pose
  of the windows, over the farthest an interpolation between A's last and B's first pose could
  need plus how new A's own recent poses are to A.
* :func:`legs_ratio` -- legs through each other: the closest the shins come in the transition over
  the closest they come in the windows, at most 1.
* :func:`root_dip_pct` -- an invented squat: how far the root goes below the lower of the windows'
  lowest root heights, % of the figure's height.
* :func:`seam_acc_ratio` -- pops at the seams: the largest joint acceleration next to a seam over
  the windows' 99th percentile.
* :func:`still_s` -- a body that stands still: the longest run of nearly motionless frames.

The constants are in :class:`MeasureParams`, each with the reason for its value.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..body import segment_distance
from ..motion_ops import yaw_matrix


@dataclass(frozen=True)
class MeasureParams:
    """The measures' constants. Chosen from what the measures are for, not fitted to any case."""

    window_s: float = 2.0           # the clips' motion compared with: about two steps of a walk
    novelty_tail_s: float = 0.5     # A's own novelty: its last 0.5 s (a short transition's length) ...
    novelty_past_s: float = 1.5     # ... against the 1.5 s before it (the rest of the 2 s window)
    seam_frames: int = 3            # a pop shows in the first frames after a seam; 3 covers a
                                    # one-frame jump's three-frame acceleration stencil
    acc_percentile: float = 99.0    # the clips' "hard" accelerations: the top 1 %, not their single
                                    # largest frame (one marker glitch would excuse any pop)
    still_speed_pct_s: float = 3.0  # a body moving under 3 % of its height per second (5 cm/s for
                                    # 1.7 m) reads as frozen; marker noise alone is 1-2 cm/s
    facing_s: float = 1.0           # the hips turn left and right with every stride of a walk
                                    # (a stride lasts about 1 s): averaged over one stride, the
                                    # heading is where the body faces, and its turning a turn

    def __post_init__(self):
        if min(self.window_s, self.novelty_tail_s, self.novelty_past_s, self.still_speed_pct_s,
               self.facing_s) <= 0:
            raise ValueError("measure durations and speeds must be > 0")
        if self.seam_frames < 1 or not 0 < self.acc_percentile <= 100:
            raise ValueError("seam_frames >= 1 and acc_percentile in (0, 100]")


MEASURES = MeasureParams()


def windows(n_frames: int, t0: int, t1: int, fps: float, window_s: float) -> tuple[slice, slice]:
    """(A's window, B's window): A's last and B's first `window_s` seconds (at least 2 frames)."""
    w = max(2, int(round(window_s * fps)))
    return slice(max(0, t0 - w), t0), slice(t1, min(n_frames, t1 + w))


# --- novelty ---------------------------------------------------------------------------------------


def aligned_poses(positions_cm: np.ndarray, headings: np.ndarray) -> np.ndarray:
    """[F, J, 3] poses seen from the root: root subtracted, turned so the heading is 0 (the pose
    without where the body is and which way it faces)."""
    rel = np.asarray(positions_cm, dtype=float) - positions_cm[:, :1]
    inv = np.swapaxes(yaw_matrix(np.asarray(headings, dtype=float)), -1, -2)      # Ry(-heading)
    return np.einsum("fij,fkj->fki", inv, rel)


def pose_distance(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Mean joint distance (cm) of poses [..., J, 3] (broadcast)."""
    return np.linalg.norm(p - q, axis=-1).mean(axis=-1)


def nearest_pose_distance(poses: np.ndarray, pool: np.ndarray) -> np.ndarray:
    """[F] each pose's mean joint distance to its nearest pose in `pool` [P, J, 3]."""
    return np.array([pose_distance(pool, p[None]).min() for p in poses]) if len(pool) else \
        np.full(len(poses), np.inf)


def novelty_ratio(positions_cm, headings, t0: int, t1: int, fps: float,
                  params: MeasureParams = MEASURES) -> float:
    """The transition's largest distance to the windows' poses over what an interpolation needs.

    Poses are root-relative and heading-aligned (:func:`aligned_poses`); a pose's novelty is its
    mean joint distance to the nearest pose of the windows (A's last and B's first
    ``params.window_s``). The numerator is the largest novelty over the transition frames. The
    denominator is half the distance between A's last and B's first pose (the farthest a linear
    interpolation between them gets from both ends) plus A's own novelty: the largest distance of
    a pose of A's last ``novelty_tail_s`` to the nearest pose of the ``novelty_past_s`` before it
    (how new poses a real motion makes in that much time). So an interpolation of the end poses
    scores at most 1; a transition through poses neither clip has scores more.
    """
    poses = aligned_poses(positions_cm, headings)
    wa, wb = windows(len(poses), t0, t1, fps, params.window_s)
    pool = np.concatenate([poses[wa], poses[wb]])
    if t1 <= t0:
        return 0.0
    worst = float(nearest_pose_distance(poses[t0:t1], pool).max())
    tail = max(1, int(round(params.novelty_tail_s * fps)))
    past = max(1, int(round(params.novelty_past_s * fps)))
    recent, before = poses[max(0, t0 - tail): t0], poses[max(0, t0 - tail - past): max(0, t0 - tail)]
    own = float(nearest_pose_distance(recent, before).max()) if len(before) else 0.0
    gap = 0.5 * float(pose_distance(poses[t0 - 1], poses[t1])) if t1 < len(poses) else 0.0
    return worst / max(gap + own, 1e-9)


# --- legs ------------------------------------------------------------------------------------------


def shin_distance(positions_cm: np.ndarray, shins) -> np.ndarray:
    """[F] closest distance (cm) between the first two shins, `shins` = [(knee, ankle), ...]
    joint indices; +inf per frame when there are fewer than two legs."""
    if len(shins) < 2:
        return np.full(len(positions_cm), np.inf)
    (k0, a0), (k1, a1) = shins[0], shins[1]
    p = positions_cm
    return segment_distance(p[:, k0], p[:, a0], p[:, k1], p[:, a1])


def legs_ratio(positions_cm, t0: int, t1: int, shins, fps: float, params: MeasureParams = MEASURES) -> float:
    """The closest the two shins (knee-ankle segments) come in the transition over the closest
    they come in the windows, at most 1: shins that never come closer than the clips' own
    closest are as far from crossing as the clips are, and further apart is nothing one sees
    (uncapped, a clip whose shins touch made any transition score 30 and ruled every mean).
    1.0 when there are not two legs (nothing can cross)."""
    if len(shins) < 2 or t1 <= t0:
        return 1.0
    d = shin_distance(positions_cm, shins)
    wa, wb = windows(len(d), t0, t1, fps, params.window_s)
    clips = min(d[wa].min(initial=np.inf), d[wb].min(initial=np.inf))
    return float(min(1.0, d[t0:t1].min() / max(clips, 1e-6)))


# --- root dip --------------------------------------------------------------------------------------


def root_dip_pct(positions_cm, t0: int, t1: int, ground_a: float, ground_b: float, fps: float,
                 height_cm: float, params: MeasureParams = MEASURES) -> float:
    """How far the root goes below the lower of the windows' lowest root heights, % of the height.

    Root heights are measured above each clip's own ground level (A's frames above `ground_a`,
    B's above `ground_b`; transition frame k of K above the level linearly between the two,
    ``ground_a + (k + 1) / (K + 1) * (ground_b - ground_a)``), so where B was placed does not
    count here (the foot figures judge that). 0 when the root never goes lower than the clips'.
    """
    y = np.asarray(positions_cm, dtype=float)[:, 0, 1]
    if t1 <= t0:
        return 0.0
    wa, wb = windows(len(y), t0, t1, fps, params.window_s)
    clips = min((y[wa] - ground_a).min(initial=np.inf), (y[wb] - ground_b).min(initial=np.inf))
    k = t1 - t0
    level = ground_a + (np.arange(1, k + 1) / (k + 1)) * (ground_b - ground_a)
    dip = clips - (y[t0:t1] - level).min()
    return float(max(0.0, dip) * 100.0 / height_cm)


# --- seams -----------------------------------------------------------------------------------------


def joint_acceleration(positions_cm: np.ndarray, fps: float) -> np.ndarray:
    """[F - 2] the largest joint acceleration (cm/s^2) of each inner frame f = 1..F-2, from the
    second difference ``p[f + 1] - 2 p[f] + p[f - 1]``."""
    p = np.asarray(positions_cm, dtype=float)
    if len(p) < 3:
        return np.zeros(0)
    return np.linalg.norm(np.diff(p, n=2, axis=0), axis=-1).max(axis=-1) * fps * fps


def seam_acc_ratio(positions_cm, t0: int, t1: int, fps: float, params: MeasureParams = MEASURES) -> float:
    """The largest joint acceleration within ``seam_frames`` of a seam over the windows' 99th
    percentile (``acc_percentile``) of their frames' largest joint acceleration.

    The seams are A's last frame (t0 - 1) and B's first (t1). Counted are the accelerations
    centred on a seam frame and on the ``seam_frames`` frames after A's seam or before B's:
    each one's three-frame stencil takes in a transition frame (one centred deeper in A or B is
    the clip's own motion). A frame-to-frame jump at a seam shows as a spike here.
    """
    p = np.asarray(positions_cm, dtype=float)
    acc = joint_acceleration(p, fps)               # acc[i] is centred on frame i + 1
    at = lambda f: acc[f - 1] if 1 <= f <= len(p) - 2 else 0.0   # noqa: E731
    n = params.seam_frames
    centres = set(range(t0 - 1, min(t0 + n, t1 + 1))) | set(range(max(t1 - n, t0 - 1), t1 + 1))
    seam = max((at(f) for f in centres), default=0.0)
    wa, wb = windows(len(p), t0, t1, fps, params.window_s)
    clips = np.concatenate([joint_acceleration(p[wa], fps), joint_acceleration(p[wb], fps)])
    ref = float(np.percentile(clips, params.acc_percentile)) if len(clips) else 0.0
    return float(seam / max(ref, 1e-9))


# --- stillness -------------------------------------------------------------------------------------


def mean_joint_speed(positions_cm: np.ndarray, fps: float) -> np.ndarray:
    """[F] each frame's mean joint speed (cm/s, root included), central differences."""
    p = np.asarray(positions_cm, dtype=float)
    if len(p) < 2:
        return np.zeros(len(p))
    return np.linalg.norm(np.gradient(p, axis=0), axis=-1).mean(axis=-1) * fps


def longest_run(mask: np.ndarray) -> int:
    """Length of the longest run of True in a 1-D bool array."""
    best = run = 0
    for m in np.asarray(mask, dtype=bool):
        run = run + 1 if m else 0
        best = max(best, run)
    return best


def still_s(positions_cm, t0: int, t1: int, fps: float, height_cm: float,
            params: MeasureParams = MEASURES) -> tuple[float, float]:
    """(transition, clips): the longest run (s) of frames whose mean joint speed is under
    ``still_speed_pct_s`` % of the height per second; the transition's over frames t0..t1-1
    (speeds from the span with A's last and B's first frame, so its ends are measured like its
    middle), the clips' the longer of the two windows' own."""
    p = np.asarray(positions_cm, dtype=float)
    limit = params.still_speed_pct_s / 100.0 * height_cm
    lo = max(0, t0 - 1)
    span = mean_joint_speed(p[lo: t1 + 1], fps)[t0 - lo: t0 - lo + (t1 - t0)]
    wa, wb = windows(len(p), t0, t1, fps, params.window_s)
    clips = max(longest_run(mean_joint_speed(p[wa], fps) < limit),
                longest_run(mean_joint_speed(p[wb], fps) < limit))
    return longest_run(span < limit) / fps, clips / fps
