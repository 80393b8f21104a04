"""Skeleton and motion as plain arrays, and forward kinematics.

Every file format is converted to these at the edge (``lsopa_cli.formats``); everything inside the
pipeline works on them. Conventions:

* joints are in file order, every parent before its children; ``parents[j] == -1`` for the root;
* ``rotations[f, j]`` is joint j's local rotation matrix (its frame expressed in its parent's
  frame), so a child's global rotation is ``G_parent @ R_local``;
* a joint's rest position relative to its parent is ``offsets[j]`` (in the parent's frame); the
  root's position in each frame is ``root_positions[f]`` (its position channels replace its OFFSET);
* lengths are in the file's own unit; ``unit_cm`` converts them to centimetres;
* the vertical axis is +Y (CMU ASF/AMC and every CMU BVH conversion).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

ROTATION_CHANNELS = ("Xrotation", "Yrotation", "Zrotation")
POSITION_CHANNELS = ("Xposition", "Yposition", "Zposition")


@dataclass
class Skeleton:
    names: list[str]                 # [J]
    parents: np.ndarray              # [J] int, -1 for the root
    offsets: np.ndarray              # [J, 3] rest offset from the parent joint
    channels: list[tuple[str, ...]]  # [J] BVH channel names of each joint, in file order
    end_sites: dict[int, np.ndarray] = field(default_factory=dict)  # joint -> End Site offset [3]
    unit_cm: float = 1.0             # centimetres per file length unit

    @property
    def n_joints(self) -> int:
        return len(self.names)

    def rotation_order(self, j: int) -> str:
        """Joint j's rotation channels as an intrinsic scipy order, e.g. "ZXY" ("" if none)."""
        return "".join(c[0] for c in self.channels[j] if c in ROTATION_CHANNELS)

    def same_topology(self, other: Skeleton) -> bool:
        return self.n_joints == other.n_joints and bool(np.array_equal(self.parents, other.parents))


@dataclass
class Motion:
    skeleton: Skeleton
    rotations: np.ndarray        # [F, J, 3, 3] local rotation matrices
    root_positions: np.ndarray   # [F, 3] root position, file units
    fps: float
    # Raw BVH channel values exactly as read ([F, C], file order), so frames that pass through the
    # tool untouched can be written back verbatim. None for sources that are not BVH.
    channel_values: np.ndarray | None = None

    @property
    def n_frames(self) -> int:
        return self.rotations.shape[0]


def global_transforms(skeleton: Skeleton, rotations: np.ndarray, root_positions: np.ndarray, joints=None):
    """Global rotations [F, J, 3, 3] and joint positions [F, J, 3] by forward kinematics.

    With `joints` (indices), only those joints and their ancestors are computed, each exactly as
    without; the other joints' entries are NaN (a foot's chain is a third of a body's joints)."""
    n_frames, n_joints = rotations.shape[:2]
    need = None
    if joints is not None:
        need = np.zeros(n_joints, bool)
        for j in joints:
            while j >= 0 and not need[j]:
                need[j] = True
                j = skeleton.parents[j]
    g_rot = np.empty_like(rotations) if need is None else np.full(rotations.shape, np.nan)
    g_pos = np.empty((n_frames, n_joints, 3)) if need is None else np.full((n_frames, n_joints, 3), np.nan)
    for j in range(n_joints):
        if need is not None and not need[j]:
            continue
        p = skeleton.parents[j]
        if p < 0:
            g_rot[:, j] = rotations[:, j]
            g_pos[:, j] = root_positions
        else:
            g_rot[:, j] = g_rot[:, p] @ rotations[:, j]
            g_pos[:, j] = g_pos[:, p] + g_rot[:, p] @ skeleton.offsets[j]
    return g_rot, g_pos


def foot_joints(names: list[str]) -> list[int]:
    """The joints whose height is the figure's contact with the ground (feet and toes, by name)."""
    return [j for j, n in enumerate(names) if "foot" in n.lower() or "toe" in n.lower()]


def joint_positions(motion: Motion) -> np.ndarray:
    """Global joint positions [F, J, 3] in file units."""
    return global_transforms(motion.skeleton, motion.rotations, motion.root_positions)[1]
