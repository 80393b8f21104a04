"""Continuous pose features for the GPDM (docs/method.md sections 1 and 5), and the way back to poses.

One feature row per frame (``raw`` layout, length 4 + 3 J):

    [0]      root height
    [1:3]    root planar velocity (x, z) in the character's own heading frame, units per second
    [3]      yaw rate, radians per second
    [4+3j:]  joint j's rotation as an exponential map relative to a per-joint reference rotation
             (the mean over the training windows); for the root, its rotation with the heading
             removed ("tilt")

Why this form: absolute root position and heading differ between takes, so the root is encoded
by what is comparable (height, velocity, turning); the exponential map relative to the joint's
mean rotation is continuous in time (no Euler wrap, no quaternion sign) as long as the joint stays
within 180 degrees of its mean, which holds for any real joint over a few seconds.

Columns that never move (joints without degrees of freedom) are dropped, the rest standardised:
``FeatureSpec`` records the reference rotations, mean, scale and which columns are kept.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import rotation
from .motion_ops import split_heading, yaw_matrix

ROOT_COLUMNS = 4
CONSTANT_STD = 1e-8   # a column whose std is below this carries no motion


@dataclass
class FeatureSpec:
    reference: np.ndarray   # [J, 3, 3] reference rotation per joint (root: of its tilt)
    mean: np.ndarray        # [Dfull] column means of the raw features
    scale: np.ndarray       # [Dfull] column standard deviations (1 where dropped)
    keep: np.ndarray        # [Dfull] bool, the columns the model sees (D = keep.sum())

    def as_group(self) -> dict:
        return {"reference": self.reference, "mean": self.mean, "scale": self.scale,
                "keep": self.keep.astype(np.int8)}

    @classmethod
    def from_group(cls, g: dict) -> FeatureSpec:
        return cls(g["reference"], g["mean"], g["scale"], g["keep"].astype(bool))


def reference_rotations(windows: list[np.ndarray]) -> np.ndarray:
    """Per-joint mean rotation [J, 3, 3] over the frames of all windows ([F_k, J, 3, 3] each)."""
    rots = np.concatenate([_with_tilt(w) for w in windows], axis=0)
    n_joints = rots.shape[1]
    return np.stack([rotation.mean_matrix(rots[:, j]) for j in range(n_joints)])


def _with_tilt(rotations: np.ndarray) -> np.ndarray:
    """Rotations with the root's replaced by its tilt (heading removed)."""
    out = rotations.copy()
    out[:, 0] = split_heading(rotations[:, 0])[1]
    return out


def raw_features(rotations: np.ndarray, root_positions: np.ndarray, fps: float,
                 reference: np.ndarray) -> np.ndarray:
    """Raw feature rows [F, 4 + 3J] of one continuous window sampled at `fps`."""
    n_frames, n_joints = rotations.shape[:2]
    psi, _ = split_heading(rotations[:, 0])
    psi = np.unwrap(psi)
    velocity = np.gradient(root_positions, axis=0) * fps
    local_velocity = np.einsum("fji,fj->fi", yaw_matrix(psi), velocity)  # Ry(-psi) v
    out = np.empty((n_frames, ROOT_COLUMNS + 3 * n_joints))
    out[:, 0] = root_positions[:, 1]
    out[:, 1] = local_velocity[:, 0]
    out[:, 2] = local_velocity[:, 2]
    out[:, 3] = np.gradient(psi) * fps
    rel = np.swapaxes(reference, -1, -2)[None] @ _with_tilt(rotations)
    out[:, ROOT_COLUMNS:] = rotation.rotvec_from_matrix(rel.reshape(-1, 3, 3)).reshape(n_frames, -1)
    return out


def fit_spec(raw: np.ndarray, reference: np.ndarray) -> FeatureSpec:
    mean = raw.mean(axis=0)
    std = raw.std(axis=0)
    keep = std > CONSTANT_STD
    return FeatureSpec(reference, mean, np.where(keep, std, 1.0), keep)


def standardise(raw: np.ndarray, spec: FeatureSpec) -> np.ndarray:
    """Model features [F, D] from raw rows [F, Dfull]."""
    return ((raw - spec.mean) / spec.scale)[:, spec.keep]


def unstandardise(features: np.ndarray, spec: FeatureSpec) -> np.ndarray:
    """Raw rows [F, Dfull] from model features [F, D]; dropped columns take their constant value."""
    raw = np.tile(spec.mean, (features.shape[0], 1))
    raw[:, spec.keep] = features * spec.scale[spec.keep] + spec.mean[spec.keep]
    return raw


def local_rotations(raw: np.ndarray, reference: np.ndarray, heading: np.ndarray) -> np.ndarray:
    """Local rotations [F, J, 3, 3] from raw rows and the root heading [F] (radians)."""
    n_frames = raw.shape[0]
    n_joints = reference.shape[0]
    rel = rotation.matrix_from_rotvec(raw[:, ROOT_COLUMNS:].reshape(-1, 3))
    rots = reference[None] @ rel.reshape(n_frames, n_joints, 3, 3)
    rots[:, 0] = yaw_matrix(heading) @ rots[:, 0]
    return rots


def integrate_root(raw: np.ndarray, dt: float, start_position: np.ndarray, start_heading: float,
                   headings: np.ndarray | None = None):
    """Root positions [F, 3] and headings [F] by trapezoidal integration of the velocity and yaw
    rate columns, starting at frame 0 from the given position and heading; heights come from the
    height column directly. Given `headings` [F], those are the headings (the yaw-rate column is
    not used) and the velocities are turned by them."""
    rate = raw[:, 3]
    if headings is not None:
        psi = np.asarray(headings, dtype=float)
    else:
        psi = start_heading + np.concatenate([[0.0], np.cumsum((rate[1:] + rate[:-1]) * dt / 2)])
    local = np.zeros((raw.shape[0], 3))
    local[:, 0] = raw[:, 1]
    local[:, 2] = raw[:, 2]
    world = np.einsum("fij,fj->fi", yaw_matrix(psi), local)
    steps = (world[1:] + world[:-1]) * dt / 2
    pos = start_position + np.concatenate([np.zeros((1, 3)), np.cumsum(steps, axis=0)])
    pos[:, 1] = raw[:, 0]
    return pos, psi
