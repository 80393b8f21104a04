"""Operations on motions as arrays: resampling in time, heading, rigid re-placement.

All functions are pure: arrays in, arrays out. The vertical axis is +Y (see skeleton.py).
"""

from __future__ import annotations

import numpy as np

from . import rotation


def smoothstep(s) -> np.ndarray:
    """3s^2 - 2s^3 on s clipped to [0, 1]: 0 to 1 with zero slope at both ends."""
    s = np.clip(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def sample(rotations: np.ndarray, root_positions: np.ndarray, fps: float, times: np.ndarray):
    """Local rotations [M, J, 3, 3] and root positions [M, 3] at `times` (seconds from frame 0).

    Rotations are slerped per joint, the root position interpolated linearly. Times must lie in
    [0, (F-1)/fps]; a time on a frame returns that frame exactly.
    """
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
        out_rot[:, j] = rotation.slerp_matrices(src_t, rotations[:, j], times)
    idx = np.round(frame[on_frame]).astype(int)
    out_rot[on_frame] = rotations[idx]
    out_pos = np.stack([np.interp(times, src_t, root_positions[:, k]) for k in range(3)], axis=1)
    return out_rot, out_pos


def smooth_sample(rotations: np.ndarray, root_positions: np.ndarray, fps: float, times: np.ndarray):
    """As :func:`sample`, but along a Catmull-Rom curve through the frames (each joint's unit
    quaternion, sign-aligned frame to frame and renormalised, and the root position): velocity
    is continuous at the frames, where a slerp turns at every frame. Played at a higher rate
    than it was made, a linear interpolation accelerates only on the source frames: at 60 fps
    from 30, every other frame jolts."""
    n_frames, n_joints = rotations.shape[:2]
    if n_frames < 3:
        return sample(rotations, root_positions, fps, times)
    frame = np.clip(np.asarray(times, dtype=float) * fps, 0.0, n_frames - 1.0)
    q = rotation.from_matrix(rotations.reshape(-1, 3, 3)).reshape(n_frames, n_joints, 4)
    for f in range(1, n_frames):
        q[f] *= np.where((q[f] * q[f - 1]).sum(-1, keepdims=True) < 0, -1.0, 1.0)
    x = np.concatenate([q.reshape(n_frames, -1), root_positions], axis=1)          # [F, 4J + 3]
    tangent = np.empty_like(x)
    tangent[1:-1] = (x[2:] - x[:-2]) / 2
    tangent[0], tangent[-1] = x[1] - x[0], x[-1] - x[-2]
    i = np.minimum(np.floor(frame).astype(int), n_frames - 2)
    u = (frame - i)[:, None]
    h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2
    y = h00 * x[i] + h10 * tangent[i] + h01 * x[i + 1] + h11 * tangent[i + 1]
    quat = y[:, :4 * n_joints].reshape(-1, n_joints, 4)
    quat /= np.linalg.norm(quat, axis=-1, keepdims=True)
    out_rot = rotation.as_matrix(rotation.normalise(quat.reshape(-1, 4))).reshape(-1, n_joints, 3, 3)
    on_frame = np.abs(frame - np.round(frame)) < 1e-9
    out_rot[on_frame] = rotations[np.round(frame[on_frame]).astype(int)]
    out_pos = y[:, 4 * n_joints:]
    out_pos[on_frame] = root_positions[np.round(frame[on_frame]).astype(int)]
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
