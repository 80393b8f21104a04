"""What the stages pass each other, in one place: the clip, model and pose-map groups of the
artifacts and the objects they stand for. Stages import these from here, never from each other.
"""

from __future__ import annotations

import json

import numpy as np

from .models.gpdm import GPDM, GPDMMap
from .models.kernels import DEFAULT_DYNAMICS, DEFAULT_OBSERVATION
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

# The kernel names a model group records, and the kernels meant when it records none. They are
# written only when they differ from these defaults, so a default fit's group holds exactly what
# it held before the kernels could be chosen.
DEFAULT_KERNELS = {"dynamics_kernel": DEFAULT_DYNAMICS, "observation_kernel": DEFAULT_OBSERVATION}


def gpdm_options(config: dict, n_features: int, q: int) -> dict:
    """GPDM constructor arguments but max_iter from the `fit` config section (lambda 'balanced' = D/q)."""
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
        **{key: cfg[key] for key in DEFAULT_KERNELS},
    }


def model_kernels(model: dict) -> dict:
    """{"dynamics_kernel": name, "observation_kernel": name} of a stored model group."""
    return {key: model.get(key, default) for key, default in DEFAULT_KERNELS.items()}


def run_fit(Y, X0, starts, alpha0, beta0, w0, options: dict, max_iter: int, progress=None) -> dict:
    """Fit and return the model group (the GPDM centres Y itself and keeps the mean for the map)."""
    gp = GPDM(max_iter=max_iter, **options).fit(Y, X0, starts, alpha0, beta0, w0, progress=progress)
    group = {
        "X": gp.X_,
        "alpha": gp.alpha_,
        "beta": gp.beta_,
        "w": gp.w_,
        "Y": np.asarray(Y, dtype=float),
        "mean": gp.mean_,
        "starts": np.asarray(starts, dtype=np.int64),
        "objective_trace": np.asarray(gp.objective_trace_, dtype=float),
        "objective": float(gp.objective_),
        "stop_reason": gp.stop_reason_,
        "n_iter": int(gp.n_iter_),
        "lambda": float(options["lam"]),
    }
    group.update({key: options[key] for key, default in DEFAULT_KERNELS.items() if options[key] != default})
    return group


def fitted_gpdm(model: dict) -> GPDM:
    """The fitted GPDM of a stored model group, rebuilt from its arrays (no refit)."""
    return GPDM.from_fitted(model["X"], model["alpha"], model["beta"], model["w"], model["Y"],
                            model["mean"], starts=model["starts"], **model_kernels(model))


def pose_map(model: dict) -> GPDMMap:
    """The latent -> feature map of a stored model group (f.mean, f.variance, f.mean_jacobian)."""
    return GPDMMap.of(fitted_gpdm(model))
