"""Operations on motions as arrays: resampling in time, heading, rigid re-placement, T-pose test.

All functions are pure: arrays in, arrays out. The vertical axis is +Y (see skeleton.py).
"""

from __future__ import annotations

import numpy as np


def smoothstep(s) -> np.ndarray:
    """3s^2 - 2s^3 on s clipped to [0, 1]: 0 to 1 with zero slope at both ends."""
    s = np.clip(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def sample(rotations: np.ndarray, root_positions: np.ndarray, fps: float, times: np.ndarray):
    """Local rotations [M, J, 3, 3] and root positions [M, 3] at `times` (seconds from frame 0).

    Rotations are slerped per joint, the root position interpolated linearly. Times must lie in
    [0, (F-1)/fps]; a time on a frame returns that frame exactly.
    """
    from scipy.spatial.transform import Rotation, Slerp
    n_frames, n_joints = rotations.shape[:2]
    src_t = np.arange(n_frames) / fps
    times = np.clip(np.asarray(times, dtype=float), 0.0, src_t[-1])
    frame = times * fps
    on_frame = np.abs(frame - np.round(frame)) < 1e-9
    if on_frame.all():
        idx = np.round(frame).astype(int)
        return rotations[idx].copy(), root_positions[idx].copy()
    out_rot = np.empty((len(times), n_joints, 3, 3))
    for j in range(n_joints):
        out_rot[:, j] = Slerp(src_t, Rotation.from_matrix(rotations[:, j]))(times).as_matrix()
    idx = np.round(frame[on_frame]).astype(int)
    out_rot[on_frame] = rotations[idx]
    out_pos = np.stack([np.interp(times, src_t, root_positions[:, k]) for k in range(3)], axis=1)
    return out_rot, out_pos


def yaw_matrix(angle) -> np.ndarray:
    """Rotation(s) about +Y by `angle` radians: [..., 3, 3]. Ry(psi) maps +Z to (sin psi, 0, cos psi)."""
    angle = np.asarray(angle, dtype=float)
    c, s = np.cos(angle), np.sin(angle)
    m = np.zeros(angle.shape + (3, 3))
    m[..., 0, 0] = c
    m[..., 0, 2] = s
    m[..., 1, 1] = 1.0
    m[..., 2, 0] = -s
    m[..., 2, 2] = c
    return m


def heading(root_rotations: np.ndarray) -> np.ndarray:
    """Heading angle [F] (radians about +Y) of the root's local +Z axis projected on the ground."""
    forward = root_rotations[..., :, 2]
    return np.arctan2(forward[..., 0], forward[..., 2])


def split_heading(root_rotations: np.ndarray):
    """(heading [F], tilt [F, 3, 3]) with root = Ry(heading) @ tilt and tilt's own heading 0."""
    psi = heading(root_rotations)
    tilt = np.swapaxes(yaw_matrix(psi), -1, -2) @ root_rotations
    return psi, tilt


def replace_rigidly(rotations, root_positions, yaw: float, anchor_from, anchor_to):
    """Rotate a motion by `yaw` about the vertical through `anchor_from`, then move it on the
    ground plane so `anchor_from` lands on `anchor_to` (heights are kept)."""
    turn = yaw_matrix(yaw)
    rot = rotations.copy()
    rot[:, 0] = turn @ rotations[:, 0]
    rel = root_positions - anchor_from
    pos = rel @ turn.T
    pos[:, 0] += anchor_to[0]
    pos[:, 2] += anchor_to[2]
    pos[:, 1] = root_positions[:, 1]
    return rot, pos


def leading_setup_frames(positions_cm: np.ndarray, max_frames: int = 10) -> int:
    """How many leading frames are an added T-pose and the ease-in after it, from global joint
    positions [F, J, 3] in cm (0 when the clip starts on motion).

    Measured on the CMU BVH conversions, as each frame's step (the mean over joints of how far
    a joint moves relative to the root to the next frame, cm): MotionBuilder style has one
    added T-pose frame (a 21 cm jump) and motion right after it (0.04-0.07 cm steps). DAZ style
    (root ``hip``) has a T-pose frame (a 29-81 cm jump, its root rotation reset to 0), then an
    ease-in that blends the joints from the T-pose into the take and decays over four steps
    (12.1, 10.8, 7.5, 2.9; 13.6, 11.9, 8.2, 3.1; 13.8, 12.3, 8.5, 3.5; 3.6, 3.5, 2.6, 1.1 on
    four takes), then overshoots and settles back over three more (0.4, 1.7, 1.0; 0.65, 2.0,
    1.2; the larger two point back against the last ease-in step, cosine -0.77 to -1.0), while
    the takes' typical step is 0.03-0.6 cm. Against the same takes in ASF/AMC (mean joint angle
    error, two takes) DAZ frames 1-3 are 7-32 deg off, frame 4 passes through the take, frames
    5-6 (the overshoot) are 3-4 deg off, and from frame 8 on the error is within the range of
    the rest of the take. So a DAZ file has 8 set-up frames: T-pose, 4 ease-in, 3 overshoot.

    The rule. `typical` is the median step over the 120 frames after the first `max_frames`,
    `normal` = max(3 * typical, 0.1 cm).

    * T-pose: the first step is over 5 cm and over 10 * typical; otherwise 0.
    * Ease-in: the next step is itself a jump (over 10 * typical and over 1 cm; measured
      23-116 * typical on DAZ files, at most 7.4 * typical for real motion put right after a
      T-pose at thousands of starting frames of real takes), and the steps after it shrink
      step by step, stay over `normal` and keep their direction (cosine >= 0.5 with the step
      before). The decay must end inside `max_frames`, on a step in the normal range or one
      turning back (cosine <= -0.5); if the steps stay large, grow or turn aside, they are
      motion, and only the T-pose frame is set-up.
    * Overshoot: after the ease-in (and at most one small turning-point step), the steps that
      point back against the ease-in's last step (cosine <= -0.5), are over `typical`, and in
      all travel less than half the ease-in did. They must end inside `max_frames`, or none
      of them count.

    Everything is counted in frames against the clip's own typical step, so a wrong frame rate
    in the header (steps twice as large at a true 60 fps) changes nothing; the overshoot is
    found by its direction, as at 60 fps it is only 2-3 times the typical step. A motion
    starting fast right after the T-pose is kept: its first step is not a jump, or its steps
    do not decay into the normal range within `max_frames`.
    """
    n_frames = positions_cm.shape[0]
    if n_frames < 3:
        return 0
    rel = positions_cm - positions_cm[:, :1]
    d = np.diff(rel, axis=0).reshape(n_frames - 1, -1)                    # [F-1, J*3]
    steps = np.linalg.norm(np.diff(rel, axis=0), axis=2).mean(axis=1)     # [F-1]
    window = min(max_frames, len(steps) - 1)
    after = steps[window: window + 120]
    typical = float(np.median(after if len(after) >= 10 else steps[1:]))
    if window < 1 or not steps[0] > max(5.0, 10.0 * typical):
        return 0
    if not (window > 2 and steps[1] > max(10.0 * typical, 1.0)):
        return 1                                    # no ease-in: the step after the jump is motion
    normal = max(3.0 * typical, 0.1)

    m = 2                                                                 # ease-in: steps 1..m-1
    while (m < window and normal < steps[m] < steps[m - 1]
           and _cosine(d[m], d[m - 1]) >= 0.5):
        m += 1
    if m == window or (steps[m] > normal and _cosine(d[m], d[m - 1]) > -0.5):
        return 1                                    # did not decay into the normal range: motion
    last, travel = d[m - 1], steps[1:m].sum()

    def back(k: int) -> bool:
        return _cosine(d[k], last) <= -0.5 and steps[k] > typical

    start = m if back(m) or steps[m] > normal else m + 1   # skip one small turning-point step
    j, moved = start, 0.0
    while j < window and back(j) and moved + steps[j] <= 0.5 * travel:
        moved += steps[j]
        j += 1
    if j == start or j == window:                   # no overshoot, or it never settled
        return m
    return j


def _cosine(a: np.ndarray, b: np.ndarray) -> float:
    norm = float(np.linalg.norm(a) * np.linalg.norm(b))
    return float(a @ b) / norm if norm > 0 else 0.0
