"""The paper's methods in the GPDM's latent space: lsopa, linear (LI) and random (RI).

Each solves for the N' transition latents x'_1..x'_N' between A's last latent a and B's first
latent b. lsopa solves the paper's constrained problem (constraints 19-21: the latents advance
along b - a, bow out of the straight line by l(i) steps, in a direction within theta(i) of C)
frame by frame with scipy's trust-constr; linear and random are its LI and RI baselines, which
report their residuals against the same constraints.
"""

from __future__ import annotations

import numpy as np

from ...errors import InputError
from ...models.gpdm import GPDM
from ..baselines import linear_path, random_path
from ..lsopa import constraint_residuals, solve_lsopa
from ..schedules import expand_l, expand_theta, resolve_direction
from .base import LatentMethod


def presets(config: dict, a: np.ndarray, b: np.ndarray, a_prev: np.ndarray | None, b_next: np.ndarray | None
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """(l [N'], theta [N'] radians, unit direction C [q] or None) from the solve config.

    A C that cannot be used is an error for lsopa only: the baselines merely report their
    residuals against it (and report none without it)."""
    cfg = config["solve"]
    n = int(cfg["frames"])
    try:
        l = expand_l(cfg["l"], n)
        theta = expand_theta(cfg["theta"], n)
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


def _ends(X, n_a):
    a, b = X[n_a - 1], X[n_a]
    a_prev = X[n_a - 2] if n_a >= 2 else None
    b_next = X[n_a + 1] if n_a + 1 < len(X) else None
    return a, b, a_prev, b_next


def _group(latents, residuals, status, l, theta, c) -> dict:
    group = {"latents": latents, "residuals": residuals, "l": l, "theta": theta, "status": status}
    if c is not None:
        group["direction"] = c
    return group


def solve_lsopa_path(X: np.ndarray, n_a: int, gp: GPDM, config: dict) -> dict:
    """gp: the fitted GPDM, whose predict decodes a latent and jacobian differentiates that."""
    a, b, a_prev, b_next = _ends(X, n_a)
    l, theta, c = presets(config, a, b, a_prev, b_next)
    result = solve_lsopa(a, b, gp.predict, l, theta, c if c is not None else "auto",
                         decode_jacobian=gp.jacobian, a_prev=a_prev, b_next=b_next)
    residuals = np.stack([result.residual_19, result.residual_20, result.residual_21], axis=1)
    return _group(result.latents, residuals, ";".join(result.status), l, theta, c)


def _baseline(make_path):
    def solve(X, n_a, gp, config) -> dict:
        a, b, a_prev, b_next = _ends(X, n_a)
        l, theta, c = presets(config, a, b, a_prev, b_next)
        latents = make_path(a, b, int(config["solve"]["frames"]), config)
        # The baselines are not solved under the constraints; their residuals say how far off they are.
        residuals = (np.stack(constraint_residuals(latents, a, b, l, theta, c), axis=1) if c is not None
                     else np.zeros((len(latents), 3)))
        return _group(latents, residuals, config["solve"]["method"], l, theta, c)
    return solve


LSOPA = LatentMethod("lsopa", "the paper's constrained latent path (LSOPA)", solve_lsopa_path)
LINEAR = LatentMethod("linear", "the paper's LI: a straight latent line",
                      _baseline(lambda a, b, n, cfg: linear_path(a, b, n)))
RANDOM = LatentMethod("random", "the paper's RI: seeded random latents",
                      _baseline(lambda a, b, n, cfg: random_path(a, b, n, seed=int(cfg["solve"]["seed"]))))
