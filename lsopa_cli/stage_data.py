"""What the stages pass each other, in one place: the clip, model and pose-map groups of the
artifacts and the objects they stand for. Stages import these from here, never from each other.
"""

from __future__ import annotations

import json

import numpy as np

from .models.gpdm import GPDMMap, fit_gpdm
from .skeleton import Motion, Skeleton

# --- the clip group (lsopa.clip, and clip_a / clip_b of every later artifact) --------------------


def slice_motion(motion: Motion, start: int, end: int) -> Motion:
    values = None if motion.channel_values is None else motion.channel_values[start:end]
    return Motion(motion.skeleton, motion.rotations[start:end], motion.root_positions[start:end],
                  motion.fps, values)


def clip_group(motion: Motion) -> dict:
    sk = motion.skeleton
    ends = sorted(sk.end_sites)
    group = {
        "joint_names": json.dumps(sk.names),
        "channels": json.dumps([list(c) for c in sk.channels]),
        "parents": np.asarray(sk.parents, dtype=np.int64),
        "offsets": np.asarray(sk.offsets, dtype=float),
        "end_site_joints": np.asarray(ends, dtype=np.int64),
        "end_site_offsets": np.asarray([sk.end_sites[j] for j in ends], dtype=float).reshape(-1, 3),
        "unit_cm": float(sk.unit_cm),
        "fps": float(motion.fps),
        "rotations": np.ascontiguousarray(motion.rotations, dtype=float),
        "root_positions": np.asarray(motion.root_positions, dtype=float),
    }
    if motion.channel_values is not None:
        group["channel_values"] = np.asarray(motion.channel_values, dtype=float)
    return group


def motion_from_group(group: dict) -> Motion:
    ends = group["end_site_joints"]
    skeleton = Skeleton(
        names=json.loads(group["joint_names"]),
        parents=np.asarray(group["parents"]),
        offsets=np.asarray(group["offsets"]),
        channels=[tuple(c) for c in json.loads(group["channels"])],
        end_sites={int(j): group["end_site_offsets"][k] for k, j in enumerate(ends)},
        unit_cm=float(group["unit_cm"]),
    )
    return Motion(skeleton, group["rotations"], group["root_positions"], float(group["fps"]),
                  group.get("channel_values"))


# --- the model group (lsopa.model; the refit group has the same layout) ---------------------------


def gpdm_options(config: dict, n_features: int, q: int) -> dict:
    """fit_gpdm keyword arguments from the `fit` config section (lambda 'balanced' = D/q)."""
    cfg = config["fit"]
    lam = n_features / q if cfg["lambda"] == "balanced" else float(cfg["lambda"])
    return {
        "lam": lam,
        "kappa": float(cfg["kappa"]),
        "bounds": {k: tuple(v) for k, v in cfg["bounds"].items()},
        "gtol": float(cfg["gtol"]),
        # Stop on the projected gradient (or the cap) only, not on a small relative decrease.
        "ftol": 0.0,
        "fixed_kernels": cfg["kernels"] == "fixed",
    }


def run_fit(Y, X0, starts, alpha0, beta0, w0, options: dict, max_iter: int, progress=None) -> dict:
    """Fit and return the model group: centres Y itself and keeps the mean for the pose map."""
    mean = Y.mean(axis=0)
    result = fit_gpdm(Y - mean, X0, starts, alpha0, beta0, w0, max_iter=max_iter,
                      progress=progress, **options)
    return {
        "X": result.X,
        "alpha": result.alpha,
        "beta": result.beta,
        "w": result.w,
        "Y": np.asarray(Y, dtype=float),
        "mean": mean,
        "starts": np.asarray(starts, dtype=np.int64),
        "objective_trace": np.asarray(result.objective_trace, dtype=float),
        "objective": float(result.objective),
        "stop_reason": result.stop_reason,
        "n_iter": int(result.n_iter),
        "lambda": float(options["lam"]),
    }


def pose_map(model: dict) -> GPDMMap:
    """The latent -> feature map of a stored model group."""
    return GPDMMap(model["X"], model["beta"], model["w"], model["Y"] - model["mean"], model["mean"])
