"""Stage 4, solve: the transition latents x'_1..x'_N' between A's last and B's first latent.

lsopa = the paper's constrained problem (METHOD.md section 3, constraints (19)-(21)), solved
frame by frame with scipy's trust-constr; linear = its LI baseline; random = its RI baseline.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..transition.baselines import linear_path, random_path
from ..transition.lsopa import constraint_residuals, solve_lsopa
from ..transition.schedules import expand_l, expand_theta, resolve_direction
from .fit import pose_map


def _schedule(spec):
    """Config form {schedule: name, ...} -> the schedules module's {name: ..., ...}."""
    if isinstance(spec, dict):
        spec = {("name" if k == "schedule" else k): v for k, v in spec.items()}
    return spec


def presets(config: dict, a, b, a_prev, b_next):
    """(l [N'], theta [N'] radians, unit direction C [q] or None) from the solve config.

    A C that cannot be used is an error for lsopa only: the baselines merely report their
    residuals against it (and report none without it)."""
    cfg = config["solve"]
    n = int(cfg["frames"])
    try:
        l = expand_l(_schedule(cfg["l"]), n)
        theta = expand_theta(_schedule(cfg["theta"]), n)
    except ValueError as err:
        raise InputError(f"config key 'solve': {err}") from None
    c = None
    if np.linalg.norm(b - a) > 0 and a.size >= 2 and np.any(l > 0):
        C = cfg["C"] if cfg["C"] == "auto" else np.asarray(cfg["C"], dtype=float)
        try:
            c = resolve_direction(C, a, b, a_prev=a_prev, b_next=b_next)
        except ValueError as err:
            if cfg["method"] == "lsopa":
                raise InputError(f"config key 'solve.C': {err}") from None
    return l, theta, c


def solve(model_art, config: dict) -> dict:
    model = model_art["model"]
    cfg = config["solve"]
    n = int(cfg["frames"])
    X = model["X"]
    n_a = int(model["starts"][1])
    a, b = X[n_a - 1], X[n_a]
    a_prev = X[n_a - 2] if n_a >= 2 else None
    b_next = X[n_a + 1] if n_a + 1 < len(X) else None
    f = pose_map(model)
    l, theta, c = presets(config, a, b, a_prev, b_next)
    method = cfg["method"]
    if method == "lsopa":
        result = solve_lsopa(a, b, f.mean, l, theta, c if c is not None else "auto",
                             decode_jacobian=f.mean_jacobian, a_prev=a_prev, b_next=b_next)
        latents = result.latents
        residuals = np.stack([result.residual_19, result.residual_20, result.residual_21], axis=1)
        status = ";".join(result.status)
    else:
        latents = linear_path(a, b, n) if method == "linear" else random_path(a, b, n, seed=int(cfg["seed"]))
        # The baselines are not solved under the constraints; their residuals say how far off they are.
        if c is not None:
            residuals = np.stack(constraint_residuals(latents, a, b, l, theta, c), axis=1)
        else:
            residuals = np.zeros((n, 3))
        status = method
    group = {
        "method": method,
        "latents": latents,
        "features": f.mean(latents),
        "variance": f.variance(latents),
        "residuals": residuals,          # [N', 3]: constraints (19), (20), (21) per frame
        "l": l,
        "theta": theta,
        "status": status,
    }
    if c is not None:
        group["direction"] = c
    return {**model_art.groups, "transition": group}
