"""The GPDM's dynamics kernel (docs/method.md section 2), alpha = (alpha_1..alpha_4):

    k(x, x') = alpha_1 exp(-alpha_2/2 |x - x'|^2) + alpha_3 x^T x'     K[i, j] = k(x_i, x_j) + delta_ij / alpha_4

With E = exp(-alpha_2/2 r2) (without alpha_1) and lin = X X^T: dK/dalpha_1 = E,
dK/dalpha_2 = -alpha_1 r2/2 * E, dK/dalpha_3 = lin, dK/dalpha_4 = -I / alpha_4^2.
"""

from __future__ import annotations

import math

import numpy as np

from .base import Kernel, add_diag, inner, matmul, rbf, rbf_grad_x, sq_dists


class RBFLinear(Kernel):
    """Scaled RBF plus a linear kernel plus white noise."""

    name = "rbf_linear"
    param_names = ("rbf_scale", "inverse_width", "linear_scale", "noise_precision")
    presets = (0.9, 1.0, 0.1, math.e)   # the paper's alpha
    # "tmp" holds alpha_3 lin while K is built, then G * E in the gradients.
    buffer_names = ("K", "E", "r2", "lin", "tmp")

    def K(self, X, params, out=None):
        """(K, {"E", "r2", "lin", "GE"}), each [n, n] (GE a buffer)."""
        out = out or {}
        lin = matmul(X, X.T, out=out.get("lin"))
        r2 = sq_dists(X, out=out.get("r2"))
        E = rbf(r2, params[1], out=out.get("E"))
        K = np.multiply(E, params[0], out=out.get("K"))
        K += np.multiply(lin, params[2], out=out.get("tmp"))
        return add_diag(K, 1.0 / params[3]), {"E": E, "r2": r2, "lin": lin, "GE": out.get("tmp")}

    def cross(self, X, Xnew, params):
        return params[0] * rbf(sq_dists(X, Xnew), params[1]) + params[2] * matmul(X, Xnew.T)

    def diag(self, Xnew, params):
        return params[0] + params[2] * np.einsum("ij,ij->i", Xnew, Xnew)

    def diag_grad_x(self, x, params):
        return 2.0 * params[2] * x

    def noise_variance(self, params):
        return 1.0 / params[3]

    def param_grad(self, G, cache, params):
        ga1 = inner(G, cache["E"])
        GE = np.multiply(cache["E"], G, out=cache["GE"])
        return np.array([ga1, -0.5 * params[0] * inner(GE, cache["r2"]), inner(G, cache["lin"]),
                         -np.trace(G) / params[3] ** 2])

    def x_grad(self, G, cache, params, X):
        GE = np.multiply(cache["E"], G, out=cache["GE"])
        return params[0] * rbf_grad_x(X, GE, params[1]) + 2.0 * params[2] * matmul(G, X)

    def cross_grad_x(self, X, x, params, k=None):
        # k holds the linear part too, so the RBF factor is recomputed rather than read off k.
        E = rbf(sq_dists(X, x[None, :]), params[1])[:, 0]
        return (-params[1] * params[0] * E)[:, None] * (x - X) + params[2] * X
