"""The GPDM's MAP objective and its analytic gradient (docs/method.md section 2).

Shapes: Y [N, D] mean-centred poses, X [N, q] latents, alpha [A] and beta [B] the dynamics and
observation kernels' hyperparameters (A = 4, B = 2 for the default kernels), w [D] (W = diag w).
``starts`` are the sorted first rows of the sequences stacked in Y (e.g. [0, N1] for clips A, B).

    L = L_Y + lam * L_X + L_prior
    L_Y     = D/2 ln|K_Y| + 1/2 tr(K_Y^-1 Y W^2 Y^T) - N sum_m ln w_m
    L_X     = q/2 ln|K_X| + 1/2 tr(K_X^-1 X_out X_out^T) + 1/2 sum_{s in starts} |x_s|^2
    L_prior = sum ln alpha + sum ln beta + sum_m w_m^2 / (2 kappa^2)

X_out = every row except the starts, X_in = the row before each X_out row, so no dynamics pair
crosses a sequence boundary and K_X is (N - |starts|) square. K_Y is the observation kernel on
X, K_X the dynamics kernel on X_in (both from the ``kernels`` registry).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.linalg import blas, cho_solve

from .kernels import DEFAULT_DYNAMICS, DEFAULT_OBSERVATION, KERNELS, Kernel, get_kernel
from .linalg import chol, chol_inv_lower, logdet


# ----------------------------------------------------------------------------- sequences
def dynamics_indices(n: int, starts: Sequence[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(in_idx, out_idx, starts) for N = n rows: X_in = X[in_idx], X_out = X[out_idx], [N-|S|].

    out_idx = all rows not in starts, in_idx = out_idx - 1: since every sequence's first row is
    a start, row out_idx - 1 is always in the same sequence.
    """
    s = np.asarray(starts, dtype=np.intp).ravel()
    if s.size == 0 or s[0] != 0:
        raise ValueError("starts must begin with 0 (the first row starts a sequence)")
    if np.any(np.diff(s) <= 0) or s[-1] >= n:
        raise ValueError(f"starts must be strictly increasing indices below N={n}, got {s.tolist()}")
    mask = np.ones(n, dtype=bool)
    mask[s] = False
    out_idx = np.flatnonzero(mask)
    return out_idx - 1, out_idx, s



# ----------------------------------------------------------------------------- objective
class GPDMObjective:
    """-ln p(X, alpha, beta, W | Y) and its gradient for fixed data Y [N, D] and sequence starts.

    Everything that does not depend on the parameters (dynamics indices, a contiguous Y, the
    kernels' work arrays) is built once here, so the optimiser's inner loop only does kernel
    algebra. The kernels are registry names or Kernel instances.
    """

    def __init__(self, Y: np.ndarray, starts: Sequence[int], lam: float = 1.0, kappa: float = 1e3,
                 dynamics_kernel: str | Kernel = DEFAULT_DYNAMICS,
                 observation_kernel: str | Kernel = DEFAULT_OBSERVATION):
        self._set_data(Y, starts, lam, kappa, dynamics_kernel, observation_kernel)
        # Work arrays reused by every value_and_grad call (see kernels.base).
        N, M = self.N, self.out_idx.size
        self._obs_work = self.obs.buffers(N)
        self._dyn_work = self.dyn.buffers(M)
        self._YF = np.asfortranarray(self.Y)   # the symm operand, so BLAS takes it uncopied

    def _set_data(self, Y, starts, lam, kappa, dynamics_kernel, observation_kernel) -> None:
        """Y, its dynamics indices, the priors' weights and the kernels (shared by the sparse
        objective)."""
        self.Y = np.ascontiguousarray(Y, dtype=np.float64)
        if self.Y.ndim != 2:
            raise ValueError(f"Y must be [N, D], got shape {self.Y.shape}")
        self.N, self.D = self.Y.shape
        self.in_idx, self.out_idx, self.starts = dynamics_indices(self.N, starts)
        self.lam = float(lam)
        self.kappa = float(kappa)
        self.dyn = get_kernel(dynamics_kernel)
        self.obs = get_kernel(observation_kernel)

    # -- parameter packing: theta = [X.ravel(), ln alpha, ln beta, ln w]
    def pack(self, X, alpha, beta, w) -> np.ndarray:
        """Natural parameters -> theta [N q + A + B + D] (see pack_log_params)."""
        return pack_log_params(X, alpha, beta, w)

    def unpack(self, theta: np.ndarray, q: int):
        """theta -> (X [N, q], alpha [A], beta [B], w [D])."""
        return unpack_log_params(theta, self.N, q, self.dyn.n_params, self.obs.n_params)

    def _check(self, X, alpha, beta, w):
        X = np.asarray(X, dtype=np.float64)
        alpha, beta, w = (np.asarray(a, dtype=np.float64).ravel() for a in (alpha, beta, w))
        if X.ndim != 2 or X.shape[0] != self.N:
            raise ValueError(f"X must be [N={self.N}, q], got {X.shape}")
        na, nb = self.dyn.n_params, self.obs.n_params
        if alpha.shape != (na,) or beta.shape != (nb,) or w.shape != (self.D,):
            raise ValueError(f"need alpha [{na}] ({self.dyn.name}), beta [{nb}] ({self.obs.name}), w [D]")
        if min(alpha.min(), beta.min(), w.min()) <= 0:
            raise ValueError("alpha, beta and w must be positive")
        return X, alpha, beta, w

    def value(self, X, alpha, beta, w) -> float:
        """L only: no K^-1 needed, just two Cholesky factors and solves."""
        X, alpha, beta, w = self._check(X, alpha, beta, w)
        N, D, q = self.N, self.D, X.shape[1]
        c = chol(self.obs.K(X, beta)[0])
        u = np.einsum("ij,ij->j", self.Y, cho_solve((c, True), self.Y, check_finite=False))
        L_Y = 0.5 * D * logdet(c) + 0.5 * u @ (w * w) - N * np.log(w).sum()
        L_X = 0.5 * float(np.sum(X[self.starts] ** 2))
        if self.out_idx.size:
            Xo = X[self.out_idx]
            cx = chol(self.dyn.K(X[self.in_idx], alpha)[0])
            L_X += 0.5 * q * logdet(cx) + 0.5 * np.sum(Xo * cho_solve((cx, True), Xo, check_finite=False))
        L_p = np.log(alpha).sum() + np.log(beta).sum() + (w @ w) / (2.0 * self.kappa**2)
        return float(L_Y + self.lam * L_X + L_p)

    def value_and_grad(self, X, alpha, beta, w):
        """(L, dL/dX [N, q], dL/dalpha [A], dL/dbeta [B], dL/dw [D]).

        With G = dL_Y/dK_Y = D/2 K^-1 - 1/2 K^-1 Y W^2 Y^T K^-1 (and G_X = q/2 K_X^-1 - 1/2 C C^T,
        C = K_X^-1 X_out, for K_X), each kernel turns its G into sum_ij G_ij dK_ij/dtheta and
        sum_ij G_ij dK_ij/dX (Kernel.grads). G is symmetric, so only its lower triangle is ever
        formed: K^-1 stays as potri leaves it, K^-1 Y is a symm and the rank-D update a syrk
        (half a GEMM), all in the memory of K, which its Cholesky factor has already taken.
        Uses the objective's work buffers, so one GPDMObjective must not be evaluated from two
        threads at once; the returned arrays are fresh.
        """
        X, alpha, beta, w = self._check(X, alpha, beta, w)
        N, D, q = self.N, self.D, X.shape[1]

        # ---- L_Y: D independent GP outputs y_m w_m sharing K_Y
        K, cache = self.obs.K(X, beta, out=self._obs_work, triangle=True)
        c = chol(K)
        logdet_y = logdet(c)
        Kinv = chol_inv_lower(c)
        B = blas.dsymm(1.0, Kinv, self._YF, lower=1)      # K^-1 Y [N, D]
        u = np.einsum("ij,ij->j", self._YF, B)            # u_m = y_m^T K^-1 y_m
        L_Y = 0.5 * D * logdet_y + 0.5 * u @ (w * w) - N * np.log(w).sum()
        G = blas.dsyrk(-0.5, B * w, beta=0.5 * D, c=Kinv, lower=1, overwrite_c=1)
        g_beta, gX = self.obs.grads(G, cache, beta, X)
        g_w = w * u - N / w

        # ---- L_X: dynamics GP x_t -> x_{t+1} on within-sequence pairs, plus start priors
        Xs = X[self.starts]
        L_X = 0.5 * float(np.sum(Xs * Xs))
        gX_dyn = np.zeros_like(X)
        gX_dyn[self.starts] = Xs
        g_alpha = np.zeros(self.dyn.n_params)
        if self.out_idx.size:
            Xi, Xo = X[self.in_idx], X[self.out_idx]
            Kx, cache_x = self.dyn.K(Xi, alpha, out=self._dyn_work, triangle=True)
            cx = chol(Kx)
            logdet_x = logdet(cx)
            Kxinv = chol_inv_lower(cx)
            C = blas.dsymm(1.0, Kxinv, Xo, lower=1)           # K_X^-1 X_out [M, q]
            L_X += 0.5 * q * logdet_x + 0.5 * np.sum(Xo * C)
            Gx = blas.dsyrk(-0.5, C, beta=0.5 * q, c=Kxinv, lower=1, overwrite_c=1)
            g_alpha, gXi = self.dyn.grads(Gx, cache_x, alpha, Xi)
            # X_in enters through K_X, X_out directly through the trace. in_idx and out_idx
            # each hold no repeats, so fancy-index += is exact.
            gX_dyn[self.in_idx] += gXi
            gX_dyn[self.out_idx] += C

        # ---- L_prior: 1/theta priors on alpha and beta, N(0, kappa^2) on each w_m
        L_p = np.log(alpha).sum() + np.log(beta).sum() + (w @ w) / (2.0 * self.kappa**2)
        lam = self.lam
        gX += lam * gX_dyn
        return (
            float(L_Y + lam * L_X + L_p),
            gX,
            lam * g_alpha + 1.0 / alpha,
            g_beta + 1.0 / beta,
            g_w + w / self.kappa**2,
        )

    def log_value_and_grad(self, theta: np.ndarray, q: int) -> tuple[float, np.ndarray]:
        """(L, dL/dtheta) in the packed log space; d/d ln p = p d/dp (same L, no Jacobian term)."""
        X, alpha, beta, w = self.unpack(np.asarray(theta, dtype=np.float64), q)
        L, gX, ga, gb, gw = self.value_and_grad(X, alpha, beta, w)
        return L, np.concatenate([gX.ravel(), alpha * ga, beta * gb, w * gw])


# One-off conveniences for the default kernels; they build a GPDMObjective per call, so loops
# should hold one instead.
def neg_log_posterior(X, alpha, beta, w, Y, starts, lam: float = 1.0, kappa: float = 1e3) -> float:
    """L(X [N, q], alpha, beta, w [D]; Y [N, D] centred, starts) as in the module docstring."""
    return GPDMObjective(Y, starts, lam, kappa).value(X, alpha, beta, w)


def neg_log_posterior_and_grad(X, alpha, beta, w, Y, starts, lam: float = 1.0, kappa: float = 1e3):
    """(L, dL/dX [N, q], dL/dalpha, dL/dbeta, dL/dw [D])."""
    return GPDMObjective(Y, starts, lam, kappa).value_and_grad(X, alpha, beta, w)


def pack_log_params(X, alpha, beta, w) -> np.ndarray:
    """theta = [X.ravel(), ln alpha, ln beta, ln w]  [N q + A + B + D]."""
    return np.concatenate([np.ravel(X), np.log(alpha), np.log(beta), np.log(w)])


def unpack_log_params(theta: np.ndarray, N: int, q: int, n_alpha: int | None = None,
                      n_beta: int | None = None):
    """Inverse of pack_log_params -> (X [N, q], alpha [n_alpha], beta [n_beta], w [D]).

    n_alpha / n_beta default to the default kernels' parameter counts.
    """
    na = KERNELS[DEFAULT_DYNAMICS].n_params if n_alpha is None else int(n_alpha)
    nb = KERNELS[DEFAULT_OBSERVATION].n_params if n_beta is None else int(n_beta)
    nq = N * q
    ex = np.exp(theta[nq:])
    return theta[:nq].reshape(N, q), ex[:na], ex[na:na + nb], ex[na + nb:]


def neg_log_posterior_and_grad_log(theta, Y, starts, q: int, lam: float = 1.0, kappa: float = 1e3):
    """(L, dL/dtheta) for theta = pack_log_params(X, alpha, beta, w), default kernels."""
    return GPDMObjective(Y, starts, lam, kappa).log_value_and_grad(theta, q)
