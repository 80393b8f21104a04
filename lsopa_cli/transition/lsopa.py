"""LSOPA: the transition latents x'_1..x'_N' between a = A's last latent and b = B's first.

With d = b - a, e = d/|d|, P = I - e e^T (projection onto omega, the hyperplane through a
perpendicular to d), t_i = i/(N'+1) and r_i = l(i)|d|/(N'+1), frame i = 1..N' solves
(Li et al. 2019, eqs. 19-22; docs/method.md section 3)

    minimise    |f(x'_i) - f(x'_{i-1})|^2            x'_0 = a, f = the decoder  [q] -> [D]
    subject to  (x'_i - a)^T e = t_i |d|                                              (19)
                |P (x'_i - a)| = r_i                                                  (20)
                angle(B'_i, c) <= theta(i),   B'_i = P (x'_i - a)                     (21)

(the squared norm has the paper's minimiser and is smooth). The feasible set is explicit:
x'_i = a + t_i d + r_i u with u a unit vector of omega within theta(i) of c — a circle arc
for q = 3 (u = cos(phi) c + sin(phi) w, |phi| <= theta), a (q-2)-sphere cap in general.

Two solvers, which must agree:

* ``"trust-constr"`` — the paper's Byrd-Hribar-Nocedal interior-point method
  (scipy.optimize.minimize(method="trust-constr")) on z = (x - a - t_i d)/r_i (unit-sized
  for every frame), where (19)-(21) read e^T z = 0, (|P z|^2 - 1)/2 = 0 (smooth, ~|Pz| - 1 near
  the sphere) and the cos form c^T z >= cos(theta) |P z| (see _cone_constraint for why not
  the linear c^T z >= cos(theta)). Gradients are analytic (J^T (f - f_prev), with
  J = decode_jacobian or central differences); the objective's Hessian is central differences
  of that gradient, the constraints' exact. It is a local method and the problem is not convex
  (on an arc the objective often has a minimum at each end), so by default it starts from the
  best point of a coarse cover of the feasible set (which includes u = c and wins ties);
  ``start="C"`` starts at u = c as the paper's setting suggests. Even so it can settle in a
  slightly worse local minimum (1 of 40 random tests: the interior-point steps leave a basin
  whose minimum lies on the cone's edge); the results stay feasible.
* ``"angle"`` — the exact parametrisation: a dense grid over phi plus bounded Brent refinement
  (q = 3, global up to the grid step), multi-start L-BFGS-B over the cap (q >= 4), or the
  one or two candidate points (q = 2).

After a trust-constr frame the latent is projected exactly onto the feasible set (closest point:
fix the e-component, rescale B' to r_i, rotate it into the cone if outside) so the next frame
starts from a feasible x'_{i-1}; the residuals before that projection are kept as ``raw_*``.

Degenerate cases (each noted in ``LsopaResult.notes``):
    |d| ~ 0          the path is a + t_i d (straight, constant when d = 0); no bow, C unused
    q = 1            omega is a point: (20)-(21) are void, the path is LI
    l(i) = 0         x'_i = a + t_i d exactly (LI's latent); (21) is void
    theta >= pi      (21) is void: any direction in omega is allowed
    C parallel to d  ValueError from ``resolve_direction``
"""

from __future__ import annotations

from dataclasses import dataclass, field
from collections.abc import Callable

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from scipy.optimize import NonlinearConstraint

from lsopa_cli.transition.baselines import linear_path, step_fractions
from lsopa_cli.transition.schedules import resolve_direction

Decode = Callable[[np.ndarray], np.ndarray]


@dataclass
class LsopaResult:
    """Transition latents and how well each frame met its constraints.

    latents      [N', q]  x'_1..x'_N'
    objective    [N']     |f(x'_i) - f(x'_{i-1})| (the paper's, unsquared), x'_0 = a
    residual_19  [N']     |(x'_i - a)^T e - t_i |d||                  (latent units)
    residual_20  [N']     ||P (x'_i - a)| - r_i|                      (latent units)
    residual_21  [N']     max(0, angle(B'_i, c) - theta(i)), radians (0 where (21) is void)
    raw_residual_19/20/21 [N']  the same before the final projection (= final for "angle")
    iterations   [N']     trust-constr iterations, or refinement iterations for "angle"
    evaluations  [N']     objective evaluations (solver's count, plus the start sampling)
    status       [N']     per-frame text: "ok", "maxiter", "linear: l = 0",
                          "degenerate: |d| ~ 0", "degenerate: q = 1", "failed: ..."
    success      [N']     bool: the solver reported convergence (True for closed-form frames)
    direction    [q]|None the unit bow direction c used (None when no bow was needed)
    projected    bool     the final exact projection was applied (trust-constr)
    notes        list     one line per degenerate case met, for the CLI to show
    """

    latents: np.ndarray
    objective: np.ndarray
    residual_19: np.ndarray
    residual_20: np.ndarray
    residual_21: np.ndarray
    raw_residual_19: np.ndarray
    raw_residual_20: np.ndarray
    raw_residual_21: np.ndarray
    iterations: np.ndarray
    evaluations: np.ndarray
    status: list[str]
    success: np.ndarray
    solver: str
    direction: np.ndarray | None = None
    projected: bool = False
    notes: list[str] = field(default_factory=list)

    @property
    def max_residual(self) -> float:
        """The largest final residual of (19), (20) and (21) over all frames."""
        return float(max(self.residual_19.max(), self.residual_20.max(), self.residual_21.max()))

    @property
    def max_raw_residual(self) -> float:
        """The largest residual before the final projection."""
        return float(max(self.raw_residual_19.max(), self.raw_residual_20.max(),
                         self.raw_residual_21.max()))


@dataclass(frozen=True)
class _Geometry:
    """a [q], d [q], |d|, e [q], and W [q, q-1]: an orthonormal basis of omega, W[:, 0] = c."""

    a: np.ndarray
    d: np.ndarray
    dn: float
    e: np.ndarray
    W: np.ndarray

    @property
    def c(self) -> np.ndarray:
        return self.W[:, 0]

    def omega(self, y: np.ndarray) -> np.ndarray:
        """P y: the component of y in omega."""
        return y - (y @ self.e) * self.e


def _geometry(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> _Geometry:
    d = b - a
    dn = float(np.linalg.norm(d))
    e = d / dn
    # Householder QR of [e, c, I] gives a full orthonormal basis whose first two columns are
    # +-e and +-c (c is already a unit vector perpendicular to e).
    Q, _ = np.linalg.qr(np.column_stack([e, c, np.eye(a.size)]))
    W = Q[:, 1:]
    W[:, 0] = c
    return _Geometry(a, d, dn, e, W)


def _frame_residuals(g: _Geometry, x: np.ndarray, t: float, r: float, theta: float):
    """(19), (20), (21) residuals of one latent x [q]; see LsopaResult."""
    y = x - g.a
    bp = g.omega(y)
    r19 = abs(y @ g.e - t * g.dn)
    r20 = abs(np.linalg.norm(bp) - r)
    if r == 0.0 or theta >= np.pi:
        return r19, r20, 0.0
    along = bp @ g.c
    # atan2 keeps small angles accurate, where arccos of a near-1 cosine loses half the digits.
    angle = np.arctan2(np.linalg.norm(bp - along * g.c), along)
    return r19, r20, max(0.0, angle - theta)


def constraint_residuals(latents, a, b, l, theta, c):
    """Residuals of (19), (20), (21) for latents [N', q]: three arrays [N'] (see LsopaResult).

    l [N'], theta [N'] (radians) and the unit direction c [q] (from resolve_direction) are the
    presets the latents were solved for. Where (21) is void (l(i) = 0 or theta(i) >= pi) its
    residual is 0; where B'_i = 0 the angle is taken as 0 and (20) reports the miss.
    """
    latents = np.atleast_2d(np.asarray(latents, dtype=float))
    a = np.asarray(a, dtype=float)
    n = latents.shape[0]
    g = _geometry(a, np.asarray(b, dtype=float), np.asarray(c, dtype=float))
    t = step_fractions(n)
    l = np.broadcast_to(np.asarray(l, dtype=float), (n,))
    theta = np.broadcast_to(np.asarray(theta, dtype=float), (n,))
    rows = [_frame_residuals(g, latents[i], t[i], l[i] * g.dn / (n + 1), theta[i])
            for i in range(n)]
    return tuple(np.array(col) for col in zip(*rows))


def _project_feasible(g: _Geometry, x: np.ndarray, t: float, r: float, theta: float) -> np.ndarray:
    """The closest point to x [q] of the frame's feasible set (circle/cap of radius r)."""
    bp = g.omega(x - g.a)
    norm = np.linalg.norm(bp)
    u = bp / norm if norm > 1e-14 * max(r, g.dn) else g.c
    along = u @ g.c
    if theta < np.pi and np.arctan2(np.linalg.norm(u - along * g.c), along) > theta:
        side = u - along * g.c
        side_n = np.linalg.norm(side)
        side = side / side_n if side_n > 1e-14 else g.W[:, 1]
        u = np.cos(theta) * g.c + np.sin(theta) * side
    return g.a + t * g.d + r * u


def _with_jacobian(decode: Decode, decode_jacobian: Decode | None):
    """x [q] -> (f(x) [D], J(x) [D, q]); central differences when no Jacobian is given."""
    if decode_jacobian is not None:
        return lambda x: (np.asarray(decode(x), float), np.asarray(decode_jacobian(x), float))

    def fj(x):
        f = np.asarray(decode(x), float)
        # Central differences: O(h^2) error, so h ~ eps^(1/3) gives gradients good to ~1e-10.
        h = 6e-6 * np.maximum(1.0, np.abs(x))
        cols = []
        for j in range(x.size):
            step = np.zeros_like(x)
            step[j] = h[j]
            diff = np.asarray(decode(x + step), float) - np.asarray(decode(x - step), float)
            cols.append(diff / (2 * h[j]))
        return f, np.column_stack(cols)

    return fj


def _frame_trust_constr(g, base, r, theta, fj, f_prev, maxiter, u0):
    """One frame by trust-constr, from x0 = base + r u0: returns (x, nit, nfev, status, success).

    base = a + t_i d [q] is the circle's centre. The variable is z = (x - base)/r, an affine
    change of x that makes every frame's problem unit-sized whatever l(i) and |d| are (with
    z = (x - a)/|d| the first frames of a sine schedule, rho ~ 0.02, ran into the iteration cap):
        (19)  e^T z = 0     (20)  (|P z|^2 - 1)/2 = 0     (21)  c^T z >= cos(theta) |P z|
    """
    from scipy.optimize import LinearConstraint, NonlinearConstraint, minimize
    cache = {}

    def pose(z):
        key = z.tobytes()
        if key not in cache:
            cache.clear()
            f, J = fj(base + r * z)
            cache[key] = (f - f_prev, J)
        return cache[key]

    res0, _ = pose(u0)
    # Normalise by the start value so the optimality tolerance is relative to the problem.
    scale = float(res0 @ res0) or 1.0

    def fun(z):
        res, _ = pose(z)
        return float(res @ res) / scale

    def jac(z):
        res, J = pose(z)
        return 2.0 * r * (J.T @ res) / scale

    def hess(z, h=1e-5):
        # Central differences of the analytic gradient (z is unit-scaled, so one h fits all):
        # Gauss-Newton 2 r^2 J^T J alone misses the decoder's curvature and took ~2x the iterations.
        cols = []
        for step in h * np.eye(z.size):
            fp, Jp = fj(base + r * (z + step))
            fm, Jm = fj(base + r * (z - step))
            cols.append((Jp.T @ (fp - f_prev) - Jm.T @ (fm - f_prev)) * (r / (h * scale)))
        H = np.column_stack(cols)
        return 0.5 * (H + H.T)

    P = np.eye(g.a.size) - np.outer(g.e, g.e)
    bow = NonlinearConstraint(lambda z: np.array([0.5 * (z @ P @ z - 1.0)]), 0.0, 0.0,
                              jac=lambda z: (P @ z)[None, :], hess=lambda z, v: v[0] * P)
    cons = [LinearConstraint(g.e[None, :], 0.0, 0.0), bow]
    if theta < np.pi:
        cons.append(_cone_constraint(P, g.c, theta))
    out = minimize(fun, u0, jac=jac, hess=hess, method="trust-constr", constraints=cons,
                   options={"maxiter": maxiter, "gtol": 1e-10, "xtol": 1e-12, "barrier_tol": 1e-10,
                            # mu0 = 1e-3 (not 0.1): fewer barrier reductions, same solutions.
                            "initial_barrier_parameter": 1e-3,
                            # A first step no larger than the cap (radius ~ sin(theta)): with
                            # the default 1 narrow cones (0.5 deg) zig-zagged to the cap.
                            "initial_tr_radius": np.sin(theta) if theta < np.pi / 2 else 1.0})
    # Status 4 ("constraint violation exceeds gtol") is judged by the caller on the residuals
    # in latent units: gtol = 1e-10 on z can be out of reach when r_i is ~1e-7.
    ok = out.status in (1, 2)
    status = {0: "maxiter", 4: "constraint gtol"}.get(out.status, "ok" if ok else
                                                        f"failed: {out.message}")
    return base + r * out.x, int(out.nit), int(out.nfev), status, ok


def _cone_constraint(P: np.ndarray, c: np.ndarray, theta: float) -> NonlinearConstraint:
    """(21) as (c^T z - cos(theta) |P z|) / sin(theta) >= 0.

    This cos form is homogeneous of degree 1 in z, so on the sphere its gradient is orthogonal
    to that of (20); the linear form c^T z >= cos(theta) is not, and for narrow cones its
    gradient is nearly parallel to (20)'s (ill-conditioned multipliers: the interior point hit
    its iteration cap at theta = 0.5 deg). Dividing by sin(theta) makes the gradient unit-sized
    on the cone's edge. |P z| is floored at 1e-12: B' = 0 is far from the sphere |P z| = 1.
    """
    from scipy.optimize import NonlinearConstraint
    ct, st = np.cos(theta), np.sin(theta)

    def norm(z):
        pz = P @ z
        return pz, max(np.linalg.norm(pz), 1e-12)

    def fun(z):
        _, n = norm(z)
        return np.array([(c @ z - ct * n) / st])

    def jac(z):
        pz, n = norm(z)
        return ((c - ct * pz / n) / st)[None, :]

    def hess(z, v):
        pz, n = norm(z)
        return (-v[0] * ct / st) * (P / n - np.outer(pz, pz) / n ** 3)

    return NonlinearConstraint(fun, 0.0, np.inf, jac=jac, hess=hess)


def _frame_angle(g, t, r, theta, decode, fj, f_prev, grid_step):
    """One frame by the exact parametrisation: returns (x, nit, nfev, status, success)."""
    q = g.a.size
    base = g.a + t * g.d
    half = min(theta, np.pi)
    count = [0]

    def cost_u(u):
        count[0] += 1
        res = np.asarray(decode(base + r * u), float) - f_prev
        return float(res @ res)

    if q == 2:
        cands = [g.c, -g.c] if theta >= np.pi else [g.c]
        costs = [cost_u(u) for u in cands]
        return base + r * cands[int(np.argmin(costs))], 0, count[0], "ok", True
    if q == 3:
        return _arc_search(g, base, r, half, cost_u, grid_step, count)
    return _cap_search(g, base, r, half, fj, f_prev, cost_u, count)


def _arc_search(g, base, r, half, cost_u, grid_step, count):
    """q = 3: u(phi) = cos(phi) c + sin(phi) w, |phi| <= half; dense grid + Brent refinement."""
    from scipy.optimize import minimize_scalar
    c, w = g.W[:, 0], g.W[:, 1]
    full = half >= np.pi
    k = max(int(np.ceil(2 * half / grid_step)), 8)
    # On the full circle the grid is periodic (no duplicate end point), on an arc it is closed.
    phis = (np.linspace(-np.pi, np.pi, k, endpoint=False) if full
            else np.linspace(-half, half, k + 1))
    step = phis[1] - phis[0]

    def cost(phi):
        return cost_u(np.cos(phi) * c + np.sin(phi) * w)

    vals = np.array([cost(p) for p in phis])
    nb_l = np.roll(vals, 1) if full else np.r_[np.inf, vals[:-1]]
    nb_r = np.roll(vals, -1) if full else np.r_[vals[1:], np.inf]
    minima = np.flatnonzero((vals <= nb_l) & (vals <= nb_r))
    # Refine the three best grid minima: a robust guard against near-ties between basins.
    best_phi, best_val, nit = phis[int(np.argmin(vals))], vals.min(), 0
    for j in minima[np.argsort(vals[minima])][:3]:
        lo, hi = phis[j] - step, phis[j] + step
        if not full:
            lo, hi = max(lo, -half), min(hi, half)
        out = minimize_scalar(cost, bounds=(lo, hi), method="bounded", options={"xatol": 1e-11})
        nit += int(out.nfev)
        if out.fun < best_val:
            best_phi, best_val = float(out.x), float(out.fun)
    u = np.cos(best_phi) * c + np.sin(best_phi) * w
    return base + r * u, nit, count[0], "ok", True


def _cap_samples(g: _Geometry, half: float, per_side: int = 12, n_dirs: int = 16) -> np.ndarray:
    """A coarse, deterministic cover of the unit directions allowed in omega: [K, q], row 0 = c.

    q = 2: c (and -c when half >= pi); q = 3: phi every half/per_side (15 deg on the full circle);
    q >= 4: alpha in {0, half/4, .., half} times +-axes of span(W[:, 1:]) and n_dirs seeded
    random directions there. Row 0 being c makes ties resolve to the preset direction.
    """
    q, c = g.a.size, g.W[:, 0]
    if q == 2:
        return np.array([c, -c] if half >= np.pi else [c])
    if q == 3:
        # phi = half k/per_side, k = 0, -1, 1, ..., -per_side, per_side — built from integers, not sorted floats, so
        # row j is the same k for every half (_start_direction relies on that).
        k = np.arange(1, per_side + 1)
        ks = np.r_[0, np.column_stack([-k, k]).ravel()]
        if half >= np.pi:
            ks = ks[:-1]   # phi = -pi and pi are one point on the full circle
        phis = min(half, np.pi) * ks / per_side
        return np.cos(phis)[:, None] * c + np.sin(phis)[:, None] * g.W[:, 1]
    V = g.W[:, 1:]
    m = V.shape[1]
    dirs = np.vstack([np.eye(m), -np.eye(m), np.random.default_rng(0).standard_normal((n_dirs, m))])
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    alphas = np.repeat(half * np.array([0.25, 0.5, 0.75, 1.0]), len(dirs))
    side = np.tile(dirs @ V.T, (4, 1))
    return np.vstack([c, np.cos(alphas)[:, None] * c + np.sin(alphas)[:, None] * side])


def _cap_search(g, base, r, half, fj, f_prev, cost_u, count):
    """q >= 4: u = cos(alpha) c + sin(alpha) V w/|w|, 0 <= alpha <= half; multi-start L-BFGS-B."""
    from scipy.optimize import minimize
    c, V = g.W[:, 0], g.W[:, 1:]
    m = V.shape[1]
    samples = _cap_samples(g, half)

    def unit(p):
        w = p[1:] / np.linalg.norm(p[1:])
        return np.cos(p[0]) * c + np.sin(p[0]) * (V @ w), w

    def fun_grad(p):
        count[0] += 1
        u, w = unit(p)
        f, J = fj(base + r * u)
        gx = 2.0 * J.T @ (f - f_prev)
        du_dal = -np.sin(p[0]) * c + np.cos(p[0]) * (V @ w)
        du_dw = np.sin(p[0]) * V @ (np.eye(m) - np.outer(w, w)) / np.linalg.norm(p[1:])
        return float((f - f_prev) @ (f - f_prev)), r * np.r_[gx @ du_dal, gx @ du_dw]

    vals = np.array([cost_u(u) for u in samples])
    best, best_val, nit = None, np.inf, 0
    for j in np.argsort(vals, kind="stable")[:4]:
        u = samples[j]
        side = V.T @ u
        # Row 0 (u = c) has no side component: any w will do, since alpha = 0 there.
        p0 = np.r_[np.arccos(np.clip(u @ c, -1, 1)), side if np.any(side) else np.eye(m)[0]]
        out = minimize(fun_grad, p0, jac=True, method="L-BFGS-B",
                       bounds=[(0.0, half)] + [(None, None)] * m,
                       options={"ftol": 1e-15, "gtol": 1e-12, "maxiter": 200})
        nit += int(out.nit)
        if out.fun < best_val:
            best, best_val = out.x, float(out.fun)
    return base + r * unit(best)[0], nit, count[0], "ok", True


def solve_lsopa(a, b, decode: Decode, l, theta, C="auto", *, decode_jacobian: Decode | None = None,
                solver: str = "trust-constr", start: str = "sampled", a_prev=None, b_next=None,
                maxiter: int = 100, grid_step: float = np.deg2rad(1.0),
                d_tol: float = 1e-9) -> LsopaResult:
    """Solve the N' = len(l) LSOPA frames in order (see the module docstring).

    a, b [q]; decode(x [q]) -> [D]; decode_jacobian(x [q]) -> [D, q] (optional: central
    differences otherwise); l [N'] >= 0; theta [N'] > 0 in radians (schedules.expand_*);
    C: a vector [q] or "auto", resolved with a_prev / b_next by schedules.resolve_direction;
    solver: "trust-constr" or "angle";
    start (trust-constr): "C" starts every frame at u = c; "sampled" (default) at the best of a
    coarse cover of the feasible set (_cap_samples, which includes u = c and prefers it on ties),
    because the problem is non-convex on the circle/cap and a local method started at c can end
    in a worse local minimum (an arc typically has one at each end);
    maxiter: trust-constr iteration cap per frame;
    grid_step: the angle solver's grid spacing in radians (q = 3);
    d_tol: |d| <= d_tol * max(1, |a|, |b|) counts as a and b coinciding.
    """
    a = np.asarray(a, dtype=float).ravel()
    b = np.asarray(b, dtype=float).ravel()
    l = np.asarray(l, dtype=float).ravel()
    theta = np.asarray(theta, dtype=float).ravel()
    if solver not in ("trust-constr", "angle"):
        raise ValueError(f"solver must be 'trust-constr' or 'angle', got {solver!r}")
    if start not in ("C", "sampled"):
        raise ValueError(f"start must be 'C' or 'sampled', got {start!r}")
    if a.shape != b.shape:
        raise ValueError(f"a and b must have the same length, got {a.size} and {b.size}")
    if l.size < 1 or theta.shape != l.shape:
        raise ValueError(f"l and theta must both have N' >= 1 values, "
                         f"got {l.size} and {theta.size}")
    if np.any(l < 0) or np.any(theta <= 0) or not np.all(np.isfinite(l) & np.isfinite(theta)):
        raise ValueError("l must be >= 0 and theta > 0 (finite) on every frame")
    n, q = l.size, a.size
    lin = linear_path(a, b, n)
    t = step_fractions(n)
    dn = float(np.linalg.norm(b - a))

    zeros = np.zeros(n)
    x = lin.copy()
    fj = _with_jacobian(decode, decode_jacobian)
    notes, status = [], ["linear: l = 0" if li == 0 else "ok" for li in l]
    degenerate = None
    if dn <= d_tol * max(1.0, np.linalg.norm(a), np.linalg.norm(b)):
        degenerate = ("|d| ~ 0",
                      f"a and b coincide (|d| = {dn:.3g}): straight path a + t d, no bow")
    elif q == 1 and np.any(l > 0):
        degenerate = ("q = 1",
                      "q = 1: omega is a point, so the bow l(i) was dropped and the path is LI")
    if degenerate is not None or not np.any(l > 0):
        if degenerate is not None:
            notes.append(degenerate[1])
            status = [f"degenerate: {degenerate[0]}"] * n
        return LsopaResult(latents=x, objective=_objective(decode, a, x),
                           residual_19=zeros, residual_20=zeros, residual_21=zeros,
                           raw_residual_19=zeros, raw_residual_20=zeros, raw_residual_21=zeros,
                           iterations=np.zeros(n, int), evaluations=np.zeros(n, int), status=status,
                           success=np.ones(n, bool), solver=solver, direction=None, projected=False,
                           notes=notes)

    c = resolve_direction(C, a, b, a_prev=a_prev, b_next=b_next)
    g = _geometry(a, b, c)
    raw = np.zeros((n, 3))
    fin = np.zeros((n, 3))
    nit = np.zeros(n, int)
    nfev = np.zeros(n, int)
    ok = np.ones(n, bool)
    f_prev = np.asarray(decode(a), float)
    for i in range(n):
        r = l[i] * dn / (n + 1)
        if r > 0:
            if solver == "trust-constr":
                base = a + t[i] * (b - a)
                u0, n0 = _start_direction(g, base, r, theta[i], decode, f_prev, start)
                xi, nit[i], nfev[i], status[i], ok[i] = _frame_trust_constr(
                    g, base, r, theta[i], fj, f_prev, maxiter, u0)
                nfev[i] += n0
                raw[i] = _frame_residuals(g, xi, t[i], r, theta[i])
                if status[i] == "constraint gtol" and raw[i].max() <= 1e-9:
                    status[i], ok[i] = "ok", True
                xi = _project_feasible(g, xi, t[i], r, theta[i])
            else:
                xi, nit[i], nfev[i], status[i], ok[i] = _frame_angle(
                    g, t[i], r, theta[i], decode, fj, f_prev, grid_step)
                raw[i] = _frame_residuals(g, xi, t[i], r, theta[i])
            x[i] = xi
            fin[i] = _frame_residuals(g, xi, t[i], r, theta[i])
        f_prev = np.asarray(decode(x[i]), float)
    if np.any(theta[l > 0] >= np.pi):
        notes.append("theta >= 180 deg on some frames: (21) void there, any direction allowed")
    return LsopaResult(latents=x, objective=_objective(decode, a, x),
                       residual_19=fin[:, 0], residual_20=fin[:, 1], residual_21=fin[:, 2],
                       raw_residual_19=raw[:, 0], raw_residual_20=raw[:, 1], raw_residual_21=raw[:, 2],
                       iterations=nit, evaluations=nfev, status=status, success=ok, solver=solver,
                       direction=c, projected=solver == "trust-constr", notes=notes)


def _start_direction(g, base, r, theta, decode, f_prev, start):
    """The trust-constr start u0 [q] and the number of decodes spent choosing it."""
    if start == "C":
        return g.c, 0
    half = min(theta, np.pi)
    samples = _cap_samples(g, half)
    costs = [np.sum((np.asarray(decode(base + r * u), float) - f_prev) ** 2) for u in samples]
    best = int(np.argmin(costs))
    if theta >= np.pi:
        return samples[best], len(samples)
    # Judge the samples where they are (the optimum is often on the cone's edge), but start from
    # the same sample pulled 5% toward c: the interior-point method stalls when it starts on
    # (21)'s boundary with zero slack. _cap_samples keeps its row order for any half.
    return _cap_samples(g, 0.95 * half)[best], len(samples)


def _objective(decode: Decode, a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """|f(x'_i) - f(x'_{i-1})| for latents x [N', q], x'_0 = a: an array [N']."""
    poses = np.array([np.asarray(decode(xi), float) for xi in np.vstack([a, x])])
    return np.linalg.norm(np.diff(poses, axis=0), axis=1)
