"""The GPDM's observation kernel (docs/method.md section 2), beta = (beta_1, beta_2):

    k(x, x') = exp(-beta_1/2 |x - x'|^2)        K[i, j] = k(x_i, x_j) + delta_ij / beta_2

so dK/dbeta_1 = -r2/2 * E (E the RBF factor, r2 the squared distances) and dK/dbeta_2 = -I / beta_2^2.
"""

from __future__ import annotations

import math

import numpy as np

from .base import (Kernel, add_diag, hadamard, rbf, rbf_cross_moments, rbf_moments, scaled_sq_dists, sq_dists,
                   tri_blocks)


class RBF(Kernel):
    """Unit-amplitude RBF plus white noise: k(x, x) = 1."""

    name = "rbf"
    param_names = ("inverse_width", "noise_precision")
    presets = (1.0, math.e)          # the paper's beta: unit width, noise variance 1/e
    buffer_names = ("K", "E", "GE")

    def K(self, X, params, out=None, triangle=False):
        """(K, {"E", "X", "GE"}): E [n, n] and X are what the gradients need, GE a buffer."""
        out = out or {}
        E, Xa = scaled_sq_dists(X, -0.5 * params[0], out=out.get("E"))
        K = out.get("K")
        K = np.empty_like(E) if K is None else K
        for r, c in tri_blocks(len(E), triangle):
            np.exp(E[r, c], out=E[r, c])
        np.copyto(K, E)      # whole: one call costs less than a copy per block
        cache = {"E": E, "X": X, "Xa": Xa, "GE": out.get("GE")}
        return add_diag(K, 1.0 / params[1]), cache

    def cross(self, X, Xnew, params):
        return rbf(sq_dists(X, Xnew), params[0])

    def diag(self, Xnew, params):
        return np.ones(len(Xnew))

    def diag_grad_x(self, x, params):
        return np.zeros_like(x)

    def noise_variance(self, params):
        return 1.0 / params[1]

    def param_grad(self, G, cache, params):
        return self.grads(G, cache, params, cache["X"])[0]

    def x_grad(self, G, cache, params, X):
        return self.grads(G, cache, params, X)[1]

    def grads(self, G, cache, params, X):
        # one G * E and one symm give both (rbf_moments); only G's lower triangle is read
        s, d, r2_dot = rbf_moments(hadamard(cache["E"], G, cache["GE"]), cache["Xa"])
        return np.array([-0.5 * r2_dot, -np.trace(G) / params[1] ** 2]), 2.0 * params[0] * d

    def cross_grad_x(self, X, x, params, k=None):
        # dk_i/dx = -beta_1 (x - x_i) k_i
        if k is None:
            k = self.cross(X, x[None, :], params)
        return (-params[0] * np.ravel(k))[:, None] * (x - X)

    def cross_parts(self, A, B, params, r2=None, out=None):
        out = out or {}
        E = rbf(sq_dists(A, B) if r2 is None else r2, params[0], out=out.get("E"))
        return E, {"A": A, "B": B, "E": E, "HE": out.get("HE")}

    def cross_grads(self, H, cache, params):
        HE = np.multiply(H, cache["E"], out=cache.get("HE"))
        r2_dot, dA, dB = rbf_cross_moments(HE, cache["A"], cache["B"])
        return np.array([-0.5 * r2_dot, 0.0]), -params[0] * dA, -params[0] * dB

    def noise_variance_grad(self, params):
        return np.array([0.0, -1.0 / params[1] ** 2])
