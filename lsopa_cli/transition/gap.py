"""The gap a transition fills: A's end, B's start placed in A's world, and how many frames.

Every method fills a Gap. In gap filling (``lsopa evaluate``) B's placement is the truth; in a
blend B is free, so ``place_b`` decides where it goes with a root rule that stays sane for any
transition length: the planar root velocity (in the body's heading frame) is carried from A's
exit and blended smoothly to B's entry, and the yaw rate likewise. Neither is carried forever.
In a gap longer than ``LONG_GAP_S`` (longer than any the gap-filling suite measures) each end's
planar velocity fades with time constant ``CARRY_FADE_S`` (``carry``), the same profile the pose
methods use there for the joints, so a walk into a 4 s transition slows to a stand with its legs
instead of gliding 3 m on a frozen stride. Each end's yaw rate fades from the start over
``TURN_FADE_S`` (an exponential time constant) in every gap, so the body turns at most what the
two ends' own turning carries over that time and never spins. Speeds stay within the clips' own; nothing is extrapolated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InputError
from ..motion_ops import heading, replace_rigidly, sample, smoothstep, yaw_matrix
from ..body import motion_feet
from ..skeleton import Motion, Skeleton

TURN_FADE_S = 0.5     # time constant of the exponential fade of an end's yaw rate into the transition
LONG_GAP_S = 1.5      # above this, end velocities fade instead of being carried across the gap
CARRY_FADE_S = 0.25   # ... with this time constant
VELOCITY_S = 0.1      # window over which the exit and entry velocities are measured


def carry(t: ArrayLike, gap_s: float) -> np.ndarray:
    """How much of an end's velocity is still carried t seconds away from that end, in a gap of
    gap_s seconds: all of it in a gap up to LONG_GAP_S, exp(-t / CARRY_FADE_S) in a longer one."""
    t = np.asarray(t, dtype=float)
    return np.ones_like(t) if gap_s <= LONG_GAP_S else np.exp(-t / CARRY_FADE_S)


def carried(t: ArrayLike, gap_s: float) -> np.ndarray:
    """The integral of carry from 0 to t: seconds of motion at the end's velocity (t, or at most
    CARRY_FADE_S in a long gap)."""
    t = np.asarray(t, dtype=float)
    return t if gap_s <= LONG_GAP_S else CARRY_FADE_S * (1.0 - np.exp(-t / CARRY_FADE_S))


@dataclass
class Gap:
    """A's frames up to its last, B's from its first (placed), at one frame rate, one skeleton
    (A's; lengths in A's file units). ``n_frames`` frames are to be made strictly between them.
    ``headings`` [n_frames + 2] is the root rule's heading from A's last frame to B's first in a
    blend (None where B's placement is given, as in gap filling); ``path`` [n_frames + 2, 3] the
    rule's root path along them. ``library`` is a motion_graph.GraphClips of more clips of the
    skeleton a long transition may draw segments from (``--library``), or None; ``context_s`` how
    much of A's end and B's start its own segments come from."""

    skeleton: Skeleton
    a_rotations: np.ndarray      # [Fa, J, 3, 3] local rotations
    a_root: np.ndarray           # [Fa, 3]
    b_rotations: np.ndarray      # [Fb, J, 3, 3]
    b_root: np.ndarray           # [Fb, 3]
    n_frames: int
    fps: float
    headings: np.ndarray | None = None
    path: np.ndarray | None = None
    library: object | None = None
    settings: dict | None = None  # the solve config section, for a method's own keys (None: defaults)
    # Seconds of A's end and B's start the transition may draw real frames from (the model's
    # context windows, init.context_a/b); None: the whole clips.
    context_s: tuple[float, float] | None = None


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


def place_b(a: Motion, b_rotations: np.ndarray, b_root: np.ndarray, n_frames: int
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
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
    # Step i covers (i-1)/fps .. i/fps after A's last frame and (steps-i)/fps .. before B's first.
    far_a, far_b = carry((i - 1) / fps, steps / fps), carry((steps - i) / fps, steps / fps)
    local = ((1 - blend) * far_a)[:, None] * v_a + (blend * far_b)[:, None] * v_b
    world = np.einsum("fab,fb->fa", yaw_matrix(psi[1:]), local)
    path = a.root_positions[-1] + np.concatenate([np.zeros((1, 3)), np.cumsum(world, axis=0)])
    height_b = b_root[0, 1]
    path[:, 1] = a.root_positions[-1, 1] + smoothstep(np.arange(steps + 1) / steps) * (height_b - a.root_positions[-1, 1])
    rot, pos = replace_rigidly(b_rotations, b_root, psi[-1] - float(heading(b_rotations[0, 0])), b_root[0], path[-1])
    return rot, pos, path, psi


def b_in_a_units(a: Motion, b: Motion) -> tuple[np.ndarray, np.ndarray]:
    """B's rotations and root positions at A's frame rate, lengths in A's file unit."""
    rot, pos = b.rotations, b.root_positions * (b.skeleton.unit_cm / a.skeleton.unit_cm)
    if abs(b.fps - a.fps) > 1e-9:
        times = np.arange(0.0, (b.n_frames - 1) / b.fps + 1e-9, 1.0 / a.fps)
        rot, pos = sample(rot, pos, b.fps, times)
    return rot, pos


def ground_height(skeleton: Skeleton, rotations: np.ndarray, root: np.ndarray, fps: float) -> float:
    """A clip's ground, file units: the level its feet stand at when in contact
    (:func:`lsopa_cli.body.contact_ground`; a clip without legs: its lowest joint)."""
    return motion_feet(skeleton, rotations, root, fps).ground.level_cm / skeleton.unit_cm


def blend_gap(a: Motion, b: Motion, n_frames: int, settings: dict | None = None) -> Gap:
    """The gap of a blend: all of A, all of B at A's rate, placed by the root rule, and standing
    on A's ground as played on A's skeleton (B's own root height would float or sink a figure
    whose legs are longer or shorter than A's): B's contact level meets A's, so one deep squat
    in either clip moves neither."""
    if n_frames < 1:
        raise InputError(f"the transition makes no frame at {a.fps:g} fps; raise solve.frames")
    b_rot, b_pos = b_in_a_units(a, b)
    b_pos = b_pos.copy()
    b_pos[:, 1] += (ground_height(a.skeleton, a.rotations, a.root_positions, a.fps)
                    - ground_height(a.skeleton, b_rot, b_pos, a.fps))
    b_rot, b_pos, path, psi = place_b(a, b_rot, b_pos, n_frames)
    return Gap(a.skeleton, a.rotations, a.root_positions, b_rot, b_pos, n_frames, a.fps, psi, path, settings=settings)


def given_gap(a: Motion, b: Motion, n_frames: int, settings: dict | None = None) -> Gap:
    """The gap of gap filling: A and B cut from one take, B where the take has it (its placement
    is the truth), so no root rule and no headings."""
    return Gap(a.skeleton, a.rotations, a.root_positions, b.rotations, b.root_positions, n_frames, a.fps,
               settings=settings)


def transition_frame_count(n_transition: int, model_fps: float, fps: float) -> int:
    """Output frames strictly between A's last and B's first frame: the N'+1 model steps between
    them last (N'+1)/model_fps seconds."""
    return max(int(round((n_transition + 1) * fps / model_fps)) - 1, 0)
