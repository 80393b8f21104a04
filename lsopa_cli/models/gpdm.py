"""GPDM: MAP objective and gradient, L-BFGS-B fit, and the latent-to-pose map (docs/method.md section 2).

Shapes: Y [N, D] mean-centred poses, X [N, q] latents, alpha [4], beta [2], w [D] (W = diag w).
``starts`` are the sorted first rows of the sequences stacked in Y (e.g. [0, N1] for clips A, B).

    L = L_Y + lam * L_X + L_prior
    L_Y     = D/2 ln|K_Y| + 1/2 tr(K_Y^-1 Y W^2 Y^T) - N sum_m ln w_m
    L_X     = q/2 ln|K_X| + 1/2 tr(K_X^-1 X_out X_out^T) + 1/2 sum_{s in starts} |x_s|^2
    L_prior = sum ln alpha + sum ln beta + sum_m w_m^2 / (2 kappa^2)

X_out = every row except the starts, X_in = the row before each X_out row, so no dynamics pair
crosses a sequence boundary and K_X is (N - |starts|) square.

Layout (GPflow-like): kernels live in ``kernels``; ``GPDMObjective`` is the model objective
(value and analytic gradient); ``fit_gpdm`` is the optimisation; ``GPDMMap`` is prediction.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np
from scipy.linalg import cho_solve, lapack
from scipy.optimize import minimize

from .kernels import dyn_kernel, inner, matmul, obs_cross, obs_kernel, rbf_grad_x

DEFAULT_BOUNDS = (1e-6, 1e6)  # the reference code's hyperparameter box, natural units


# ----------------------------------------------------------------------------- linear algebra
def _chol(K: np.ndarray) -> np.ndarray:
    """Lower Cholesky factor of a symmetric K [n, n], computed in K's own memory.

    K is symmetric, so K.T (Fortran-ordered for a C array) holds the same matrix and LAPACK can
    factor it in place with no copy (scipy's cho_factor would copy a C array first). Returns the
    factor as a Fortran-ordered array whose lower triangle is L and upper triangle is zero; it
    can be passed to cho_solve((c, True), ...). Raises np.linalg.LinAlgError if K is not PD.
    """
    KF = K if K.flags.f_contiguous else K.T
    c, info = lapack.dpotrf(KF, lower=1, clean=1, overwrite_a=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"kernel matrix not positive definite (potrf info={info})")
    return c


def _logdet(c: np.ndarray) -> float:
    """ln|K| = 2 sum ln diag(L) from the Cholesky factor L."""
    return 2.0 * float(np.log(np.diagonal(c)).sum())


_POTRI_MIN = 100  # below this size invert via trtri + GEMM (see _chol_inv)


def _chol_inv(c: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """K^-1 [n, n] from the factor c of _chol (c is overwritten); out: C-ordered buffer.

    G = dL/dK needs all of K^-1. LAPACK potri forms it from L in n^3/3 multiply-adds, a third
    of cho_solve(c, I), and fills the lower triangle; the upper is the zero _chol left there, so
    the full inverse is c + c^T with the diagonal counted once. For small n, L^-1 (trtri) then
    L^-T L^-1 in one GEMM is twice as fast and avoids OpenBLAS's threaded lauum, which on a
    loaded 2-core machine stalls for milliseconds even at n = 20.
    """
    n = c.shape[0]
    if n < _POTRI_MIN:
        Li, info = lapack.dtrtri(c, lower=1, overwrite_c=1)
        if info != 0:
            raise np.linalg.LinAlgError(f"trtri failed (info={info})")
        return matmul(Li.T, Li, out=out)
    inv, info = lapack.dpotri(c, lower=1, overwrite_c=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"potri failed (info={info})")
    full = np.add(inv, inv.T, out=out)
    full[np.arange(n), np.arange(n)] *= 0.5
    return full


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

    Everything that does not depend on the parameters (dynamics indices, a contiguous Y) is
    built once here, so the optimiser's inner loop only does kernel algebra.
    """

    def __init__(self, Y: np.ndarray, starts: Sequence[int], lam: float = 1.0, kappa: float = 1e3):
        self.Y = np.ascontiguousarray(Y, dtype=np.float64)
        if self.Y.ndim != 2:
            raise ValueError(f"Y must be [N, D], got shape {self.Y.shape}")
        self.N, self.D = self.Y.shape
        self.in_idx, self.out_idx, self.starts = dynamics_indices(self.N, starts)
        self.lam = float(lam)
        self.kappa = float(kappa)
        # [N, N] / [M, M] work arrays reused by every value_and_grad call (see kernels.py).
        N, M = self.N, self.out_idx.size
        self._work = {k: np.empty((N, N)) for k in ("K", "E", "r2", "Kinv")}
        self._work.update({k: np.empty((M, M)) for k in ("Kx", "Ex", "r2x", "lin", "Kxinv", "tmp")})
        self._work.update({k: np.empty((N, self.D)) for k in ("B", "Bw")})

    # -- parameter packing: theta = [X.ravel(), ln alpha, ln beta, ln w]
    def pack(self, X, alpha, beta, w) -> np.ndarray:
        """Natural parameters -> theta [N q + 6 + D] (see pack_log_params)."""
        return pack_log_params(X, alpha, beta, w)

    def unpack(self, theta: np.ndarray, q: int):
        """theta -> (X [N, q], alpha [4], beta [2], w [D])."""
        return unpack_log_params(theta, self.N, q)

    def _check(self, X, alpha, beta, w):
        X = np.asarray(X, dtype=np.float64)
        alpha, beta, w = (np.asarray(a, dtype=np.float64).ravel() for a in (alpha, beta, w))
        if X.ndim != 2 or X.shape[0] != self.N:
            raise ValueError(f"X must be [N={self.N}, q], got {X.shape}")
        if alpha.shape != (4,) or beta.shape != (2,) or w.shape != (self.D,):
            raise ValueError("need alpha [4], beta [2], w [D]")
        if min(alpha.min(), beta.min(), w.min()) <= 0:
            raise ValueError("alpha, beta and w must be positive")
        return X, alpha, beta, w

    def value(self, X, alpha, beta, w) -> float:
        """L only: no K^-1 needed, just two Cholesky factors and solves."""
        X, alpha, beta, w = self._check(X, alpha, beta, w)
        N, D, q = self.N, self.D, X.shape[1]
        c = _chol(obs_kernel(X, beta)[0])
        u = np.einsum("ij,ij->j", self.Y, cho_solve((c, True), self.Y, check_finite=False))
        L_Y = 0.5 * D * _logdet(c) + 0.5 * u @ (w * w) - N * np.log(w).sum()
        L_X = 0.5 * float(np.sum(X[self.starts] ** 2))
        if self.out_idx.size:
            Xo = X[self.out_idx]
            cx = _chol(dyn_kernel(X[self.in_idx], alpha)[0])
            L_X += 0.5 * q * _logdet(cx) + 0.5 * np.sum(Xo * cho_solve((cx, True), Xo, check_finite=False))
        L_p = np.log(alpha).sum() + np.log(beta).sum() + (w @ w) / (2.0 * self.kappa**2)
        return float(L_Y + self.lam * L_X + L_p)

    def value_and_grad(self, X, alpha, beta, w):
        """(L, dL/dX [N, q], dL/dalpha [4], dL/dbeta [2], dL/dw [D]).

        With G = dL_Y/dK_Y = D/2 K^-1 - 1/2 K^-1 Y W^2 Y^T K^-1, every kernel gradient is
        sum_ij G_ij dK_ij/dtheta (same for K_X with G_X = q/2 K_X^-1 - 1/2 C C^T, C = K_X^-1 X_out).
        Uses the objective's work buffers, so one GPDMObjective must not be evaluated from two
        threads at once; the returned arrays are fresh.
        """
        X, alpha, beta, w = self._check(X, alpha, beta, w)
        N, D, q, Y = self.N, self.D, X.shape[1], self.Y
        wk = self._work

        # ---- L_Y: D independent GP outputs y_m w_m sharing K_Y
        K, E, r2 = obs_kernel(X, beta, out=(wk["K"], wk["E"], wk["r2"]))
        c = _chol(K)
        logdet = _logdet(c)
        Kinv = _chol_inv(c, out=wk["Kinv"])
        B = matmul(Kinv, Y, out=wk["B"])               # K^-1 Y [N, D]
        u = np.einsum("ij,ij->j", Y, B)                   # u_m = y_m^T K^-1 y_m
        L_Y = 0.5 * D * logdet + 0.5 * u @ (w * w) - N * np.log(w).sum()
        Bw = np.multiply(B, w, out=wk["Bw"])
        G = matmul(Bw, Bw.T, out=Kinv, alpha=-0.5, beta=0.5 * D)  # in K^-1's memory
        trG = np.trace(G)
        GE = np.multiply(E, G, out=E)                     # E is not needed any more
        gX = rbf_grad_x(X, GE, beta[0])
        g_beta = np.array([-0.5 * inner(GE, r2), -trG / beta[1] ** 2])
        g_w = w * u - N / w

        # ---- L_X: dynamics GP x_t -> x_{t+1} on within-sequence pairs, plus start priors
        Xs = X[self.starts]
        L_X = 0.5 * float(np.sum(Xs * Xs))
        gX_dyn = np.zeros_like(X)
        gX_dyn[self.starts] = Xs
        g_alpha = np.zeros(4)
        if self.out_idx.size:
            Xi, Xo = X[self.in_idx], X[self.out_idx]
            Kx, Ex, r2x, lin = dyn_kernel(
                Xi, alpha, out=(wk["Kx"], wk["Ex"], wk["r2x"], wk["lin"], wk["tmp"])
            )
            cx = _chol(Kx)
            logdet_x = _logdet(cx)
            Kxinv = _chol_inv(cx, out=wk["Kxinv"])
            C = matmul(Kxinv, Xo)                               # K_X^-1 X_out [M, q]
            L_X += 0.5 * q * logdet_x + 0.5 * np.sum(Xo * C)
            Gx = matmul(C, C.T, out=Kxinv, alpha=-0.5, beta=0.5 * q)
            ga1 = inner(Gx, Ex)
            GEx = np.multiply(Ex, Gx, out=Ex)
            g_alpha[:] = (
                ga1,
                -0.5 * alpha[0] * inner(GEx, r2x),
                inner(Gx, lin),
                -np.trace(Gx) / alpha[3] ** 2,
            )
            # X_in enters through K_X (RBF and linear parts), X_out directly through the trace.
            # in_idx and out_idx each hold no repeats, so fancy-index += is exact.
            gX_dyn[self.in_idx] += alpha[0] * rbf_grad_x(Xi, GEx, alpha[1]) + 2.0 * alpha[2] * matmul(Gx, Xi)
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


# One-off conveniences; they build a GPDMObjective per call, so loops should hold one instead.
def neg_log_posterior(X, alpha, beta, w, Y, starts, lam: float = 1.0, kappa: float = 1e3) -> float:
    """L(X [N, q], alpha [4], beta [2], w [D]; Y [N, D] centred, starts) as in the module docstring."""
    return GPDMObjective(Y, starts, lam, kappa).value(X, alpha, beta, w)


def neg_log_posterior_and_grad(X, alpha, beta, w, Y, starts, lam: float = 1.0, kappa: float = 1e3):
    """(L, dL/dX [N, q], dL/dalpha [4], dL/dbeta [2], dL/dw [D])."""
    return GPDMObjective(Y, starts, lam, kappa).value_and_grad(X, alpha, beta, w)


def pack_log_params(X, alpha, beta, w) -> np.ndarray:
    """theta = [X.ravel(), ln alpha, ln beta, ln w]  [N q + 6 + D]."""
    return np.concatenate([np.ravel(X), np.log(alpha), np.log(beta), np.log(w)])


def unpack_log_params(theta: np.ndarray, N: int, q: int):
    """Inverse of pack_log_params -> (X [N, q], alpha [4], beta [2], w [D])."""
    nq = N * q
    ex = np.exp(theta[nq:])
    return theta[:nq].reshape(N, q), ex[:4], ex[4:6], ex[6:]


def neg_log_posterior_and_grad_log(theta, Y, starts, q: int, lam: float = 1.0, kappa: float = 1e3):
    """(L, dL/dtheta [N q + 6 + D]) for theta = pack_log_params(X, alpha, beta, w)."""
    return GPDMObjective(Y, starts, lam, kappa).log_value_and_grad(theta, q)


# ----------------------------------------------------------------------------- optimisation
@dataclass
class GPDMFit:
    """Result of fit_gpdm.

    objective_trace[k] is L after k L-BFGS-B iterations (so [0] is the start, len = n_iter + 1);
    objective is L evaluated afresh at the returned parameters. stop_reason is "converged"
    (projected gradient <= gtol), "ftol" (relative decrease of L <= ftol), "max_iter",
    "max_fun", "abnormal" (line search failed: usually round-off at a minimum), "skipped"
    (max_iter = 0: the start is returned as it is) or scipy's text.
    """

    X: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray
    w: np.ndarray
    objective_trace: list = field(default_factory=list)
    stop_reason: str = ""
    n_iter: int = 0
    objective: float = float("nan")
    message: str = ""


def _stop_reason(message: str) -> str:
    m = message.upper()
    for key, reason in (
        ("PROJECTED GRADIENT", "converged"),  # 401 "<= PGTOL" and 503 "SUFFICIENTLY SMALL"
        ("RELATIVE REDUCTION", "ftol"),
        ("ITERATIONS REACHED", "max_iter"),
        ("EVALUATIONS EXCEEDS", "max_fun"),
        ("ABNORMAL", "abnormal"),
    ):
        if key in m:
            return reason
    return message.strip().lower() or "unknown"


def _log_bounds(bounds: Mapping | None, name: str, n: int) -> list[tuple[float | None, float | None]]:
    """Natural-unit bounds for one group -> n log-space (lo, hi) pairs (None = unbounded)."""
    spec = DEFAULT_BOUNDS if bounds is None or name not in bounds else bounds[name]
    if spec is None:
        spec = (None, None)
    pairs = [tuple(spec)] * n if np.ndim(spec[0]) == 0 and len(spec) == 2 else [tuple(p) for p in spec]
    if len(pairs) != n:
        raise ValueError(f"bounds[{name!r}]: need (lo, hi) or {n} pairs, got {len(pairs)}")
    out = []
    for lo, hi in pairs:
        if lo is not None and hi is not None and lo > hi:
            raise ValueError(f"bounds[{name!r}]: lower bound {lo} > upper bound {hi}")
        if hi is not None and hi <= 0:
            raise ValueError(f"bounds[{name!r}]: upper bound must be positive, got {hi}")
        out.append((np.log(lo) if lo is not None and lo > 0 else None, None if hi is None else np.log(hi)))
    return out


def fit_gpdm(
    Y: np.ndarray,
    X0: np.ndarray,
    starts: Sequence[int],
    alpha0,
    beta0,
    w0,
    lam: float = 1.0,
    kappa: float = 1e3,
    bounds: Mapping | None = None,
    max_iter: int = 1000,
    gtol: float = 1e-5,
    progress: Callable[[int, float], None] | None = None,
    ftol: float = 2.220446049250313e-09,
    max_fun: int | None = None,
    fixed_kernels: bool = False,
) -> GPDMFit:
    """MAP fit of the GPDM: minimise L over (X, ln alpha, ln beta, ln w) jointly with L-BFGS-B.

    Y [N, D] centred, X0 [N, q] (e.g. PCA), alpha0 [4], beta0 [2], w0 [D] initial values.
    bounds: {"alpha"|"beta"|"w": (lo, hi) or a list of per-entry pairs} in natural units;
    a missing group gets DEFAULT_BOUNDS, None (or a None side) means unbounded. X is never
    bounded. The bounds matter: unbounded, alpha_4 (dynamics noise precision) drifts to ~1e8 on
    real data and L keeps falling. gtol = L-BFGS-B's projected-gradient tolerance, ftol its
    relative-decrease tolerance (scipy's default). progress(k, L_k) is called for k = 0 (start)
    and after every iteration. Deterministic.

    fixed_kernels=True holds alpha and beta at alpha0 and beta0 (their bounds are ignored) and
    optimises only X and w. Plain MAP over the hyperparameters has no interior optimum on real
    mocap windows (alpha4 and beta2 run to the upper bound and L keeps falling); with the kernels
    fixed, ln|K_X| (whose linear part grows with |X|^2) and the w prior bound the problem, and
    L-BFGS-B stops on its projected-gradient test.
    """
    obj = GPDMObjective(Y, starts, lam, kappa)
    X0 = np.asarray(X0, dtype=np.float64)
    X0, alpha0, beta0, w0 = obj._check(X0, alpha0, beta0, w0)
    N, q = X0.shape
    lb = [(None, None)] * (N * q)
    for name, n, v in (("alpha", 4, alpha0), ("beta", 2, beta0), ("w", obj.D, w0)):
        lv = np.log(v)
        if fixed_kernels and name != "w":
            # L-BFGS-B treats a variable whose bounds coincide as fixed (zero projected gradient).
            lb += [(float(x), float(x)) for x in lv]
            continue
        gb = _log_bounds(bounds, name, n)
        bad = [i for i, (lo, hi) in enumerate(gb) if (lo is not None and lv[i] < lo - 1e-12)
               or (hi is not None and lv[i] > hi + 1e-12)]
        if bad:
            raise ValueError(f"initial {name}[{bad[0]}] = {v[bad[0]]:g} lies outside its bounds")
        lb += gb

    if max_iter == 0:  # L-BFGS-B would still take one step; keep the start as it is
        value = obj.value(X0, alpha0, beta0, w0)
        return GPDMFit(X=X0.copy(), alpha=alpha0, beta=beta0, w=w0, objective_trace=[value],
                       stop_reason="skipped", n_iter=0, objective=value)

    trace: list[float] = []

    def fun(theta):
        if not trace:  # scipy evaluates x0 first: that is iteration 0 (and must not fail)
            L, g = obj.log_value_and_grad(theta, q)
            trace.append(L)
            if progress is not None:
                progress(0, L)
            return L, g
        try:
            return obj.log_value_and_grad(theta, q)
        except np.linalg.LinAlgError:
            # A trial step made a kernel numerically singular: +inf makes the line search
            # shrink the step instead of aborting the whole fit.
            return np.inf, np.zeros_like(theta)

    def callback(intermediate_result):  # scipy passes the new iterate and its L
        L = float(intermediate_result.fun)
        trace.append(L)
        if progress is not None:
            progress(len(trace) - 1, L)

    res = minimize(
        fun,
        obj.pack(X0, alpha0, beta0, w0),
        jac=True,
        method="L-BFGS-B",
        bounds=lb,
        callback=callback,
        options={"maxiter": int(max_iter), "gtol": float(gtol), "ftol": float(ftol),
                 "maxfun": int(max_fun) if max_fun is not None else max(15000, 20 * int(max_iter))},
    )
    X, alpha, beta, w = obj.unpack(res.x, q)
    message = str(res.message)
    return GPDMFit(
        X=X.copy(),
        alpha=alpha,
        beta=beta,
        w=w,
        objective_trace=trace,
        stop_reason=_stop_reason(message),
        n_iter=int(res.nit),
        objective=obj.value(X, alpha, beta, w),
        message=message,
    )


# ----------------------------------------------------------------------------- prediction
class GPDMMap:
    """The latent-to-pose map f (METHOD eq. 9) of a fitted GPDM, with its variance and Jacobian.

        f(x)        = mean + Y^T K_Y^-1 k(x)                k(x) = [k_Y(x_i, x)]_i  [N]
        sigma^2(x)  = k(x, x) - k(x)^T K_Y^-1 k(x)          k(x, x) = 1 (noise-free, see below)

    sigma^2 is the variance of the noise-free latent function in kernel units: ~1/beta_2-ish
    small on the training latents, -> 1 far from them (where f falls back to the mean pose).
    Pass include_noise=True to add 1/beta_2 (the variance of a new noisy observation). Output m
    has variance sigma^2 / w_m^2 (W scales each output; the mean is unaffected by W).
    """

    def __init__(self, X, beta, w, Y, mean):
        self.X = np.ascontiguousarray(X, dtype=np.float64)         # [N, q]
        self.beta = np.asarray(beta, dtype=np.float64).ravel()    # [2]
        self.w = np.asarray(w, dtype=np.float64).ravel()          # [D]
        self.mean_ = np.asarray(mean, dtype=np.float64).ravel()   # [D]
        K, _, _ = obs_kernel(self.X, self.beta)
        self._cho = (_chol(K), True)
        # K^-1 Y once: every mean and Jacobian is then one [N]-long contraction.
        self._KinvY = cho_solve(self._cho, np.asarray(Y, dtype=np.float64), check_finite=False)

    @classmethod
    def from_fit(cls, fit: GPDMFit, Y, mean) -> "GPDMMap":
        """Build from a GPDMFit and the centred Y [N, D] and mean [D] it was fitted on."""
        return cls(fit.X, fit.beta, fit.w, Y, mean)

    def _cross(self, Xnew):
        Xnew = np.atleast_2d(np.asarray(Xnew, dtype=np.float64))
        return Xnew, obs_cross(self.X, Xnew, self.beta)          # [N, M]

    def mean(self, Xnew) -> np.ndarray:
        """f(Xnew): [M, q] -> [M, D] (a single [q] gives [D])."""
        single = np.ndim(Xnew) == 1
        _, k = self._cross(Xnew)
        out = self.mean_ + matmul(k.T, self._KinvY)
        return out[0] if single else out

    def variance(self, Xnew, include_noise: bool = False) -> np.ndarray:
        """sigma^2(Xnew): [M, q] -> [M] (a single [q] gives a scalar array)."""
        single = np.ndim(Xnew) == 1
        _, k = self._cross(Xnew)
        v = cho_solve(self._cho, k, check_finite=False)           # K^-1 k  [N, M]
        var = 1.0 - np.einsum("ij,ij->j", k, v)
        var = np.maximum(var, 0.0)                                # round-off near data
        if include_noise:
            var += 1.0 / self.beta[1]
        return var[0] if single else var

    def mean_jacobian(self, x) -> np.ndarray:
        """df/dx at one latent x [q] -> [D, q].

        dk_i/dx = -beta_1 (x - x_i) k_i, so J = (K^-1 Y)^T [-beta_1 (x - X) * k[:, None]].
        """
        x = np.asarray(x, dtype=np.float64).ravel()
        _, k = self._cross(x)
        dk = (-self.beta[0] * k[:, 0])[:, None] * (x - self.X)    # [N, q]
        return matmul(self._KinvY.T, dk)

    def variance_grad(self, x) -> np.ndarray:
        """d sigma^2/dx at one latent x [q] -> [q] (for penalising latents in empty space)."""
        x = np.asarray(x, dtype=np.float64).ravel()
        _, k = self._cross(x)
        v = cho_solve(self._cho, k, check_finite=False)[:, 0]
        dk = (-self.beta[0] * k[:, 0])[:, None] * (x - self.X)
        return -2.0 * v @ dk
