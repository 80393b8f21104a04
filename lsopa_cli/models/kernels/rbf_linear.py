"""The GPDM's dynamics kernel (docs/method.md section 2), alpha = (alpha_1..alpha_4):

    k(x, x') = alpha_1 exp(-alpha_2/2 |x - x'|^2) + alpha_3 x^T x'     K[i, j] = k(x_i, x_j) + delta_ij / alpha_4

With E = exp(-alpha_2/2 r2) (without alpha_1) and lin = X X^T: dK/dalpha_1 = E,
dK/dalpha_2 = -alpha_1 r2/2 * E, dK/dalpha_3 = lin, dK/dalpha_4 = -I / alpha_4^2.
"""

from __future__ import annotations

import math

import numpy as np

from .base import (Kernel, add_diag, hadamard, matmul, rbf, rbf_cross_moments, rbf_moments, scaled_sq_dists,
                   sq_dists, sym_matmul, sym_update, tri_blocks)


class RBFLinear(Kernel):
    """Scaled RBF plus a linear kernel plus white noise."""

    name = "rbf_linear"
    param_names = ("rbf_scale", "inverse_width", "linear_scale", "noise_precision")
    presets = (0.9, 1.0, 0.1, math.e)   # the paper's alpha
    buffer_names = ("K", "E", "GE")

    def K(self, X, params, out=None, triangle=False):
        """(K, {"E", "X", "GE"}): E [n, n] and X are what the gradients need, GE a buffer."""
        out = out or {}
        E, Xa = scaled_sq_dists(X, -0.5 * params[1], out=out.get("E"))
        K = out.get("K")
        K = np.empty_like(E) if K is None else K
        for r, c in tri_blocks(len(E), triangle):
            np.exp(E[r, c], out=E[r, c])
        np.multiply(E, params[0], out=K)      # whole: one call costs less than one per block
        if triangle:    # += alpha_3 X X^T on the triangle read (K.T's lower), half a GEMM
            sym_update(K, X, params[2])
        else:
            K = matmul(X, X.T, out=K, alpha=params[2], beta=1.0)   # in the GEMM
        cache = {"E": E, "X": X, "Xa": Xa, "GE": out.get("GE")}
        return add_diag(K, 1.0 / params[3]), cache

    def cross(self, X, Xnew, params):
        return params[0] * rbf(sq_dists(X, Xnew), params[1]) + params[2] * matmul(X, Xnew.T)

    def diag(self, Xnew, params):
        return params[0] + params[2] * np.einsum("ij,ij->i", Xnew, Xnew)

    def diag_grad_x(self, x, params):
        return 2.0 * params[2] * x

    def noise_variance(self, params):
        return 1.0 / params[3]

    def param_grad(self, G, cache, params):
        return self.grads(G, cache, params, cache["X"])[0]

    def x_grad(self, G, cache, params, X):
        return self.grads(G, cache, params, X)[1]

    def grads(self, G, cache, params, X):
        # sum G * E = sum of GE's row sums and sum G * X X^T = sum X * (G X): the contractions
        # come from two symm products, not from [n, n] passes (only G's lower triangle is read).
        s, d, r2_dot = rbf_moments(hadamard(cache["E"], G, cache["GE"]), cache["Xa"])
        GX = sym_matmul(G, X)
        gp = np.array([s.sum(), -0.5 * params[0] * r2_dot, float(np.sum(X * GX)),
                       -np.trace(G) / params[3] ** 2])
        return gp, 2.0 * params[0] * params[1] * d + 2.0 * params[2] * GX

    def cross_grad_x(self, X, x, params, k=None):
        # k holds the linear part too, so the RBF factor is recomputed rather than read off k.
        E = rbf(sq_dists(X, x[None, :]), params[1])[:, 0]
        return (-params[1] * params[0] * E)[:, None] * (x - X) + params[2] * X

    def cross_parts(self, A, B, params, r2=None, out=None):
        out = out or {}
        E = rbf(sq_dists(A, B) if r2 is None else r2, params[1], out=out.get("E"))
        K = np.multiply(E, params[0], out=out.get("K"))
        K = matmul(A, B.T, out=K, alpha=params[2], beta=1.0)
        return K, {"A": A, "B": B, "E": E, "HE": out.get("HE")}

    def cross_grads(self, H, cache, params):
        A, B = cache["A"], cache["B"]
        HE = np.multiply(H, cache["E"], out=cache.get("HE"))
        r2_dot, dA, dB = rbf_cross_moments(HE, A, B)
        HB, HA = matmul(H, B), matmul(H.T, A)
        gp = np.array([HE.sum(), -0.5 * params[0] * r2_dot, float(np.sum(A * HB)), 0.0])
        c = -params[0] * params[1]
        return gp, c * dA + params[2] * HB, c * dB + params[2] * HA

    def noise_variance_grad(self, params):
        return np.array([0.0, 0.0, 0.0, -1.0 / params[3] ** 2])
