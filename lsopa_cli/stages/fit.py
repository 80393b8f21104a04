"""Stage 3, fit: GPDM MAP on the two context windows (two sequences, METHOD.md section 2)."""

from __future__ import annotations

import numpy as np

from ..models.gpdm import GPDMMap, fit_gpdm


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


def fit(init_art, config: dict, progress=None) -> dict:
    init = init_art["init"]
    Y, X0 = init["Y"], init["X0"]
    cfg = config["fit"]
    options = gpdm_options(config, Y.shape[1], X0.shape[1])
    model = run_fit(Y, X0, init["starts"], cfg["alpha"], cfg["beta"], np.full(Y.shape[1], float(cfg["w"])),
                    options, int(cfg["max_iter"]), progress)
    return {**init_art.groups, "model": model}
