"""Error figures of a transition against the frames that were cut out (all lengths in cm).

Er (the paper's eq. 23): per frame, the mean over the M joints of the 3-D distance between the
true and the estimated joint position.
"""

from __future__ import annotations

import numpy as np


def er_per_frame(truth: np.ndarray, estimate: np.ndarray) -> np.ndarray:
    """[K] mean joint distance per frame of global positions [K, J, 3]."""
    return np.linalg.norm(truth - estimate, axis=2).mean(axis=1)


def er_root_relative(truth: np.ndarray, estimate: np.ndarray) -> np.ndarray:
    """[K] Er with each frame's root subtracted: the pose error without the trajectory's."""
    return er_per_frame(truth - truth[:, :1], estimate - estimate[:, :1])


def rotation_error_deg(truth_rot: np.ndarray, est_rot: np.ndarray) -> np.ndarray:
    """[K] mean geodesic angle (degrees) between true and estimated local joint rotations."""
    rel = np.swapaxes(truth_rot, -1, -2) @ est_rot
    cos = (np.trace(rel, axis1=-2, axis2=-1) - 1) / 2
    return np.degrees(np.arccos(np.clip(cos, -1, 1))).mean(axis=1)


def mean_acceleration(positions: np.ndarray) -> float:
    """Mean joint acceleration magnitude (cm per frame^2) of positions [F, J, 3]."""
    return float(np.linalg.norm(np.diff(positions, n=2, axis=0), axis=2).mean())


def smoothness_ratio(truth_span: np.ndarray, est_span: np.ndarray) -> float:
    """Mean acceleration of the estimate over the truth's, both including A's last and B's first
    frame (so a jump at a seam counts): 1 = as smooth as the real motion, > 1 = jerkier."""
    return mean_acceleration(est_span) / max(mean_acceleration(truth_span), 1e-12)


def foot_joints(names: list[str]) -> list[int]:
    return [j for j, n in enumerate(names) if "foot" in n.lower() or "toe" in n.lower()]


def foot_skating(positions: np.ndarray, feet: list[int], ground: float, contact_cm: float = 3.0) -> float:
    """Mean horizontal slide (cm per frame) of feet while in ground contact (within contact_cm of
    the take's ground level, at both ends of the step). 0 when no foot touches the ground."""
    if not feet:
        return 0.0
    p = positions[:, feet]
    low = p[..., 1] < ground + contact_cm
    contact = low[1:] & low[:-1]
    slide = np.linalg.norm(np.diff(p[..., [0, 2]], axis=0), axis=2)
    return float(slide[contact].mean()) if contact.any() else 0.0
