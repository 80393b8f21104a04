"""The GPDM as an estimator (docs/method.md section 2): L-BFGS-B MAP fit and the latent-to-pose map.

    model = GPDM(lam=..., bounds=..., fixed_kernels=True).fit(Y, X0, starts, alpha0, beta0, w0)
    model.predict(Xnew), model.predict_var(Xnew), model.jacobian(x), model.predict_var_grad(x)
    GPDM.from_fitted(X, alpha, beta, w, Y, mean)        # a stored model, without refitting

Layout (GPflow-like): kernels live in ``kernels`` (a registry by name); ``objective`` holds the
model objective (value and analytic gradient); ``GPDM`` is the optimisation and prediction.
``fit_gpdm``/``GPDMFit`` and ``GPDMMap`` are the earlier functional forms, thin wrappers kept
only for the finite-difference and naive-loop tests written against them; the pipeline calls
GPDM itself.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import cho_solve
from scipy.optimize import minimize

from .kernels import DEFAULT_DYNAMICS, DEFAULT_OBSERVATION, get_kernel, matmul
from .linalg import chol
from .objective import (  # noqa: F401  (re-exported: the objective's public names live here too)
    GPDMObjective,
    dynamics_indices,
    neg_log_posterior,
    neg_log_posterior_and_grad,
    neg_log_posterior_and_grad_log,
    pack_log_params,
    unpack_log_params,
)
from .sparse import SparseGPDMObjective
from .validation import NotFittedError, check_is_fitted  # noqa: F401

DEFAULT_BOUNDS = (1e-6, 1e6)  # the reference code's box for w, natural units (kernels: default_bounds)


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


def _log_bounds(bounds: Mapping | None, name: str, n: int, default=DEFAULT_BOUNDS):
    """Natural-unit bounds for one group -> n log-space (lo, hi) pairs (None = unbounded)."""
    spec = default if bounds is None or name not in bounds else bounds[name]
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


class GPDM:
    """Gaussian Process Dynamical Model: MAP latents, hyperparameters and scales, and the map f.

    Hyperparameters (constructor, kept as given): lam (dynamics weight), kappa (width of the w
    prior), bounds ({"alpha"|"beta"|"w": (lo, hi) or per-entry pairs} in natural units; a missing
    group gets its kernel's default_bounds, w DEFAULT_BOUNDS; None or a None side = unbounded; X
    is never bounded), gtol / ftol (L-BFGS-B's projected-gradient and relative-decrease tests),
    max_iter, max_fun (default max(15000, 20 max_iter)), fixed_kernels, dynamics_kernel and
    observation_kernel (registry names, see kernels.KERNELS), center (fit centres Y itself),
    inducing (None: the exact objective; a count M: fit the sparse DTC objective of
    ``sparse`` on M inducing latents, O(N M^2) an evaluation; objective_ is then that
    objective's value, while the map below stays the exact one on all N latents).

    The bounds matter: unbounded, the dynamics noise precision drifts to ~1e8 on real data and L
    keeps falling. fixed_kernels=True holds alpha and beta at alpha0 and beta0 (their bounds are
    ignored) and optimises only X and w: plain MAP over the hyperparameters has no interior
    optimum on real mocap windows, while with the kernels fixed ln|K_X| and the w prior bound
    the problem and L-BFGS-B stops on its projected-gradient test.

    Learned state (after fit, or set by from_fitted): X_ [N, q], alpha_ [A], beta_ [B], w_ [D],
    mean_ [D] (the pose the map falls back to), observation_kernel_ and
    dynamics_kernel_ (the Kernel objects). fit also records objective_trace_ (L after k
    iterations, [0] the start, len = n_iter_ + 1), objective_ (L afresh at the result),
    n_iter_, message_ (scipy's) and stop_reason_: "converged", "ftol", "max_iter", "max_fun",
    "abnormal" (line search failed: usually round-off at a minimum), "skipped" (max_iter = 0:
    the start is returned as it is) or scipy's text.

    The map (METHOD eq. 9), with k(x) = [k_Y(x_i, x)]_i the observation kernel's cross-kernel:

        f(x)        = mean_ + Yc^T K_Y^-1 k(x)
        sigma^2(x)  = k_Y(x, x) - k(x)^T K_Y^-1 k(x)     (noise-free latent function)

    sigma^2 is in kernel units (for the default kernel ~1/beta_2-ish on the training latents and
    -> k(x, x) = 1 far from them, where f falls back to mean_); output m has variance
    sigma^2 / w_m^2 (W scales each output and does not enter the mean).
    """

    def __init__(self, lam: float = 1.0, kappa: float = 1e3, bounds: Mapping | None = None,
                 gtol: float = 1e-5, ftol: float = 2.220446049250313e-09, max_iter: int = 1000,
                 max_fun: int | None = None, fixed_kernels: bool = False,
                 dynamics_kernel: str = DEFAULT_DYNAMICS, observation_kernel: str = DEFAULT_OBSERVATION,
                 center: bool = True, inducing: int | None = None):
        self.lam = lam
        self.kappa = kappa
        self.bounds = bounds
        self.gtol = gtol
        self.ftol = ftol
        self.max_iter = max_iter
        self.max_fun = max_fun
        self.fixed_kernels = fixed_kernels
        self.dynamics_kernel = dynamics_kernel
        self.observation_kernel = observation_kernel
        self.center = center
        self.inducing = inducing

    # ------------------------------------------------------------------------- fitting
    def fit(self, Y: np.ndarray, X0: np.ndarray, starts: Sequence[int], alpha0: ArrayLike, beta0: ArrayLike,
            w0: ArrayLike,
            progress: Callable[[int, float], None] | None = None) -> GPDM:
        """Minimise L over (X, ln alpha, ln beta, ln w) jointly with L-BFGS-B; returns self.

        Y [N, D] poses (centred here unless center=False), X0 [N, q] (e.g. PCA), alpha0 [A],
        beta0 [B], w0 [D] initial values; starts as in ``objective``. progress(k, L_k) is called
        for k = 0 (the start) and after every iteration. Deterministic.
        """
        Y = np.asarray(Y, dtype=np.float64)
        if Y.ndim != 2:
            raise ValueError(f"Y must be [N, D], got shape {Y.shape}")
        mean = Y.mean(axis=0) if self.center else np.zeros(Y.shape[1])
        Yc = Y - mean if self.center else Y
        if self.inducing is None:
            obj = GPDMObjective(Yc, starts, self.lam, self.kappa, self.dynamics_kernel, self.observation_kernel)
        else:
            obj = SparseGPDMObjective(Yc, starts, self.inducing, self.lam, self.kappa, self.dynamics_kernel,
                                      self.observation_kernel)
        X0, alpha0, beta0, w0 = obj._check(np.asarray(X0, dtype=np.float64), alpha0, beta0, w0)
        N, q = X0.shape
        lb = [(None, None)] * (N * q) + self._param_bounds(obj, alpha0, beta0, w0)
        max_iter = int(self.max_iter)

        if max_iter == 0:  # L-BFGS-B would still take one step; keep the start as it is
            value = obj.value(X0, alpha0, beta0, w0)
            self._set_fitted(X0.copy(), alpha0, beta0, w0, obj.Y, mean)
            return self._record([value], "skipped", 0, value, "")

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

        max_fun = self.max_fun
        res = minimize(
            fun,
            obj.pack(X0, alpha0, beta0, w0),
            jac=True,
            method="L-BFGS-B",
            bounds=lb,
            callback=callback,
            options={"maxiter": max_iter, "gtol": float(self.gtol), "ftol": float(self.ftol),
                     "maxfun": int(max_fun) if max_fun is not None else max(15000, 20 * max_iter)},
        )
        X, alpha, beta, w = obj.unpack(res.x, q)
        message = str(res.message)
        self._set_fitted(X.copy(), alpha, beta, w, obj.Y, mean)
        return self._record(trace, _stop_reason(message), int(res.nit),
                            obj.value(self.X_, alpha, beta, w), message)

    def _param_bounds(self, obj: GPDMObjective, alpha0, beta0, w0) -> list:
        """Log-space bounds of [ln alpha, ln beta, ln w]; ValueError if a start lies outside."""
        out = []
        for name, v, default in (("alpha", alpha0, obj.dyn.default_bounds),
                                 ("beta", beta0, obj.obs.default_bounds), ("w", w0, DEFAULT_BOUNDS)):
            lv = np.log(v)
            if self.fixed_kernels and name != "w":
                # L-BFGS-B treats a variable whose bounds coincide as fixed (zero projected gradient).
                out += [(float(x), float(x)) for x in lv]
                continue
            gb = _log_bounds(self.bounds, name, len(v), default)
            bad = [i for i, (lo, hi) in enumerate(gb) if (lo is not None and lv[i] < lo - 1e-12)
                   or (hi is not None and lv[i] > hi + 1e-12)]
            if bad:
                raise ValueError(f"initial {name}[{bad[0]}] = {v[bad[0]]:g} lies outside its bounds")
            out += gb
        return out

    def _record(self, trace, stop_reason, n_iter, objective, message) -> GPDM:
        self.objective_trace_ = trace
        self.stop_reason_ = stop_reason
        self.n_iter_ = n_iter
        self.objective_ = objective
        self.message_ = message
        return self

    @classmethod
    def from_fitted(cls, X: np.ndarray, alpha: ArrayLike, beta: ArrayLike, w: ArrayLike, Y: np.ndarray,
                    mean: np.ndarray, **params: object) -> GPDM:
        """A fitted model from stored state, without refitting: X, alpha, beta, w and mean as a
        fit learned them, Y [N, D] the poses it was fitted on (as passed to fit, uncentred),
        params the constructor's (the kernels). The fit's record (objective_trace_, ...) is not set."""
        mean = np.asarray(mean, dtype=np.float64).ravel()
        return cls(**params)._set_fitted(X, alpha, beta, w, np.asarray(Y, dtype=np.float64) - mean, mean)

    def _set_fitted(self, X, alpha, beta, w, Yc, mean) -> GPDM:
        """Set the learned state and the map's K_Y factor; Yc [N, D] the centred poses. alpha
        may be None for a map-only model (the dynamics kernel is not needed to predict)."""
        obs, dyn = get_kernel(self.observation_kernel), get_kernel(self.dynamics_kernel)
        X = np.ascontiguousarray(X, dtype=np.float64)
        beta = np.asarray(beta, dtype=np.float64).ravel()
        alpha = None if alpha is None else np.asarray(alpha, dtype=np.float64).ravel()
        w, mean = (np.asarray(a, dtype=np.float64).ravel() for a in (w, mean))
        Yc = np.asarray(Yc, dtype=np.float64)
        if X.ndim != 2 or Yc.ndim != 2 or len(X) != len(Yc) or w.size != Yc.shape[1] or mean.size != w.size:
            raise ValueError(f"need X [N, q], Y [N, D], w [D], mean [D], got {X.shape}, {Yc.shape}, "
                             f"{w.shape}, {mean.shape}")
        for name, v, kern in (("alpha", alpha, dyn), ("beta", beta, obs)):
            if v is not None and v.shape != (kern.n_params,):
                raise ValueError(f"{name} must have {kern.n_params} values ({kern.name} kernel), got {v.size}")
        self.observation_kernel_, self.dynamics_kernel_ = obs, dyn
        self.X_, self.alpha_, self.beta_, self.w_, self.mean_ = X, alpha, beta, w, mean
        # K_Y^-1 Yc once: every prediction and Jacobian is then one [N]-long contraction.
        self._cho = (chol(obs.K(X, beta)[0]), True)
        self._KinvY = cho_solve(self._cho, Yc, check_finite=False)
        return self

    # ------------------------------------------------------------------------- prediction
    def _cross(self, Xnew):
        check_is_fitted(self, "X_")
        Xnew = np.atleast_2d(np.asarray(Xnew, dtype=np.float64))
        return Xnew, self.observation_kernel_.cross(self.X_, Xnew, self.beta_)   # [N, M]

    def predict(self, Xnew: ArrayLike) -> np.ndarray:
        """f(Xnew): [M, q] -> [M, D] (a single [q] gives [D])."""
        single = np.ndim(Xnew) == 1
        _, k = self._cross(Xnew)
        out = self.mean_ + matmul(k.T, self._KinvY)
        return out[0] if single else out

    def predict_var(self, Xnew: ArrayLike, include_noise: bool = False) -> np.ndarray:
        """sigma^2(Xnew): [M, q] -> [M] (a single [q] gives a scalar array); include_noise adds
        the observation noise (the variance of a new noisy observation)."""
        single = np.ndim(Xnew) == 1
        Xnew, k = self._cross(Xnew)
        v = cho_solve(self._cho, k, check_finite=False)           # K^-1 k  [N, M]
        var = self.observation_kernel_.diag(Xnew, self.beta_) - np.einsum("ij,ij->j", k, v)
        var = np.maximum(var, 0.0)                                # round-off near data
        if include_noise:
            var += self.observation_kernel_.noise_variance(self.beta_)
        return var[0] if single else var

    def jacobian(self, x: ArrayLike) -> np.ndarray:
        """df/dx at one latent x [q] -> [D, q]: J = (K^-1 Yc)^T dk/dx."""
        x = np.asarray(x, dtype=np.float64).ravel()
        _, k = self._cross(x)
        return matmul(self._KinvY.T, self.observation_kernel_.cross_grad_x(self.X_, x, self.beta_, k))

    def predict_var_grad(self, x: ArrayLike) -> np.ndarray:
        """d sigma^2/dx at one latent x [q] -> [q] (for penalising latents in empty space)."""
        x = np.asarray(x, dtype=np.float64).ravel()
        _, k = self._cross(x)
        kern = self.observation_kernel_
        v = cho_solve(self._cho, k, check_finite=False)[:, 0]
        return kern.diag_grad_x(x, self.beta_) - 2.0 * v @ kern.cross_grad_x(self.X_, x, self.beta_, k)


# ----------------------------------------------------------------------------- earlier forms
@dataclass
class GPDMFit:
    """Result of fit_gpdm: GPDM's learned state and fit record without the underscores."""

    X: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray
    w: np.ndarray
    objective_trace: list = field(default_factory=list)
    stop_reason: str = ""
    n_iter: int = 0
    objective: float = float("nan")
    message: str = ""


def fit_gpdm(Y: np.ndarray, X0: np.ndarray, starts: Sequence[int], alpha0: ArrayLike, beta0: ArrayLike,
             w0: ArrayLike, lam: float = 1.0, kappa: float = 1e3, bounds: Mapping | None = None,
             max_iter: int = 1000, gtol: float = 1e-5, progress: Callable[[int, float], None] | None = None,
             ftol: float = 2.220446049250313e-09, max_fun: int | None = None,
             fixed_kernels: bool = False) -> GPDMFit:
    """GPDM(...).fit on an already centred Y [N, D] (center=False), default kernels, as a GPDMFit."""
    m = GPDM(lam=lam, kappa=kappa, bounds=bounds, gtol=gtol, ftol=ftol, max_iter=max_iter,
             max_fun=max_fun, fixed_kernels=fixed_kernels, center=False)
    m.fit(Y, X0, starts, alpha0, beta0, w0, progress=progress)
    return GPDMFit(X=m.X_, alpha=m.alpha_, beta=m.beta_, w=m.w_, objective_trace=m.objective_trace_,
                   stop_reason=m.stop_reason_, n_iter=m.n_iter_, objective=m.objective_, message=m.message_)


class GPDMMap:
    """A fitted GPDM's latent-to-pose map under its earlier names: mean = GPDM.predict,
    variance = predict_var, mean_jacobian = jacobian, variance_grad = predict_var_grad.
    ``model`` is the GPDM."""

    def __init__(self, X: np.ndarray, beta: ArrayLike, w: ArrayLike, Y: np.ndarray, mean: np.ndarray) -> None:
        """X [N, q], beta and w of a fit, Y [N, D] the centred poses it was fitted on, mean [D]."""
        self.model = GPDM()._set_fitted(X, None, beta, w, Y, mean)

    @classmethod
    def from_fit(cls, fit: GPDMFit, Y: np.ndarray, mean: np.ndarray) -> GPDMMap:
        """Build from a GPDMFit and the centred Y [N, D] and mean [D] it was fitted on."""
        return cls(fit.X, fit.beta, fit.w, Y, mean)

    def mean(self, Xnew: ArrayLike) -> np.ndarray:
        return self.model.predict(Xnew)

    def variance(self, Xnew: ArrayLike, include_noise: bool = False) -> np.ndarray:
        return self.model.predict_var(Xnew, include_noise)

    def mean_jacobian(self, x: ArrayLike) -> np.ndarray:
        return self.model.jacobian(x)

    def variance_grad(self, x: ArrayLike) -> np.ndarray:
        return self.model.predict_var_grad(x)
