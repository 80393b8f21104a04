"""The gap a transition fills: A's end, B's start placed in A's world, and how many frames.

Every method fills a Gap. In gap filling (``lsopa evaluate``) B's placement is the truth; in a
blend B is free, so ``place_b`` decides where it goes with a root rule that stays sane for any
transition length: the planar root velocity (in the body's heading frame) is carried from A's
exit and blended smoothly to B's entry, and the yaw rate likewise, but each end's yaw rate fades
out over ``TURN_FADE_S`` seconds, so the body turns at most what the two ends' own turning
carries over that time and never spins through a long transition. Speeds stay within the clips'
own; nothing is extrapolated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..motion_ops import heading, replace_rigidly, sample, yaw_matrix
from ..skeleton import Motion, Skeleton, global_transforms

TURN_FADE_S = 0.5     # how long an end's yaw rate is carried into the transition
VELOCITY_S = 0.1      # window over which the exit and entry velocities are measured


@dataclass
class Gap:
    """A's frames up to its last, B's from its first (placed), at one frame rate, one skeleton
    (A's; lengths in A's file units). ``n_frames`` frames are to be made strictly between them."""

    skeleton: Skeleton
    a_rotations: np.ndarray      # [Fa, J, 3, 3] local rotations
    a_root: np.ndarray           # [Fa, 3]
    b_rotations: np.ndarray      # [Fb, J, 3, 3]
    b_root: np.ndarray           # [Fb, 3]
    n_frames: int
    fps: float


def smoothstep(s: np.ndarray) -> np.ndarray:
    return s * s * (3.0 - 2.0 * s)


def _end_rates(rotations, root, fps, at_end: bool):
    """(planar velocity in the heading frame [3] per frame, yaw rate per frame) at a clip end."""
    w = max(1, min(int(round(VELOCITY_S * fps)), len(root) - 1))
    if w < 1:
        return np.zeros(3), 0.0
    i, j = (-1 - w, -1) if at_end else (0, w)
    psi = np.unwrap(heading(rotations[[i, j], 0]))
    step = (root[j] - root[i]) / w
    step[1] = 0.0
    local = yaw_matrix(-heading(rotations[i if not at_end else j, 0])) @ step
    return local, float(psi[1] - psi[0]) / w


def place_b(a: Motion, b_rotations, b_root, n_frames: int):
    """B's rotations and root positions re-placed (turned about the vertical, moved on the
    ground) so it starts where the root rule carries A's last frame after n_frames + 1 steps.
    Returns (rotations, root_positions, root path [n_frames + 2, 3] from A's last frame to B's
    first, headings [n_frames + 2])."""
    fps = a.fps
    v_a, w_a = _end_rates(a.rotations, a.root_positions, fps, at_end=True)
    v_b, w_b = _end_rates(b_rotations, b_root, fps, at_end=False)
    steps = n_frames + 1
    i = np.arange(1, steps + 1)
    blend = smoothstep(i / steps)
    fade = TURN_FADE_S * fps
    yaw_rate = (1 - blend) * w_a * np.exp(-(i - 1) / fade) + blend * w_b * np.exp(-(steps - i) / fade)
    psi0 = float(heading(a.rotations[-1, 0]))
    psi = psi0 + np.concatenate([[0.0], np.cumsum(yaw_rate)])
    local = (1 - blend)[:, None] * v_a + blend[:, None] * v_b
    world = np.einsum("fab,fb->fa", yaw_matrix(psi[1:]), local)
    path = a.root_positions[-1] + np.concatenate([np.zeros((1, 3)), np.cumsum(world, axis=0)])
    height_b = b_root[0, 1]
    path[:, 1] = a.root_positions[-1, 1] + smoothstep(np.arange(steps + 1) / steps) * (height_b - a.root_positions[-1, 1])
    rot, pos = replace_rigidly(b_rotations, b_root, psi[-1] - float(heading(b_rotations[0, 0])), b_root[0], path[-1])
    return rot, pos, path, psi


def b_in_a_units(a: Motion, b: Motion):
    """B's rotations and root positions at A's frame rate, lengths in A's file unit."""
    rot, pos = b.rotations, b.root_positions * (b.skeleton.unit_cm / a.skeleton.unit_cm)
    if abs(b.fps - a.fps) > 1e-9:
        times = np.arange(0.0, (b.n_frames - 1) / b.fps + 1e-9, 1.0 / a.fps)
        rot, pos = sample(rot, pos, b.fps, times)
    return rot, pos


def foot_joints(names: list[str]) -> list[int]:
    """The joints whose height is the figure's contact with the ground (feet and toes)."""
    return [j for j, n in enumerate(names) if "foot" in n.lower() or "toe" in n.lower()]


def ground_height(skeleton: Skeleton, rotations, root) -> float:
    """The lowest foot (or, with no foot joint, any joint) height over a clip, file units."""
    feet = foot_joints(skeleton.names) or list(range(skeleton.n_joints))
    return float(global_transforms(skeleton, rotations, root)[1][:, feet, 1].min())


def blend_gap(a: Motion, b: Motion, n_frames: int) -> Gap:
    """The gap of a blend: all of A, all of B at A's rate, placed by the root rule, and standing
    on A's ground as played on A's skeleton (B's own root height would float or sink a figure
    whose legs are longer or shorter than A's)."""
    if n_frames < 1:
        raise InputError(f"the transition makes no frame at {a.fps:g} fps; raise solve.frames")
    b_rot, b_pos = b_in_a_units(a, b)
    b_pos = b_pos.copy()
    b_pos[:, 1] += (ground_height(a.skeleton, a.rotations, a.root_positions)
                    - ground_height(a.skeleton, b_rot, b_pos))
    b_rot, b_pos, _, _ = place_b(a, b_rot, b_pos, n_frames)
    return Gap(a.skeleton, a.rotations, a.root_positions, b_rot, b_pos, n_frames, a.fps)


def transition_frame_count(n_transition: int, model_fps: float, fps: float) -> int:
    """Output frames strictly between A's last and B's first frame: the N'+1 model steps between
    them last (N'+1)/model_fps seconds."""
    return max(int(round((n_transition + 1) * fps / model_fps)) - 1, 0)
