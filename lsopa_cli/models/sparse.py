"""A sparse GPDM objective for long contexts: both GPs under the DTC (projected process)
approximation on M inducing inputs (docs/method.md, "Long contexts: the sparse fit").

Each of the GPDM's two GPs (docs/method.md section 2) has a term

    L_GP = P/2 ln|K| + 1/2 sum_m c_m r_m^T K^-1 r_m        K = k(X, X) + s2 I  [n, n]

(observations: inputs X, targets the columns y_m of Y, P = D, c_m = w_m^2, s2 = 1/beta_2;
dynamics: inputs X_in, targets X_out, P = q, c = 1, s2 = 1/alpha_4). DTC (the deterministic
training conditional of Lawrence's sparse GP-LVM; Quinonero-Candela and Rasmussen's unifying
view) replaces k(X, X) by its Nystrom approximation through inducing inputs Z [M, q]:

    C = K_nm K_mm^-1 K_mn + s2 I,      K_nm = k(X, Z) [n, M],  K_mm = k(Z, Z) + jitter I

and by the matrix inversion and determinant lemmas, with A = s2 K_mm + K_mn K_nm [M, M]:

    ln|C| = (n - M) ln s2 + ln|A| - ln|K_mm|,      C^-1 = (I - K_nm A^-1 K_mn) / s2

so no [n, n] array is formed and one evaluation costs O(n M^2 + n M P) instead of O(n^3).
The inducing inputs are latent points themselves, Z = X[inducing_rows(...)] (a fixed, evenly
spaced subset of each sequence's frames): they move with the latents and take their gradient
from both roles, so no parameter is added and Z can never drift off the trajectory. The rest
of L (start priors, priors on alpha, beta, w) is the exact objective's.

The approximation serves the fit only: the fitted X, alpha, beta and w are an ordinary GPDM's,
and the map f (GPDM.predict) conditions on all N latents exactly, which at N = 600 is one
Cholesky factor of a few milliseconds, done once.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .kernels import DEFAULT_DYNAMICS, DEFAULT_OBSERVATION, Kernel, add_diag, matmul, sq_dists
from .linalg import chol, chol_inv, logdet
from .objective import GPDMObjective, dynamics_indices


@dataclass(frozen=True)
class SparseParams:
    # fit.approximation: auto uses the sparse fit above this many frames (the model's N, the two
    # context windows together). The default contexts (60 + 60 frames) stay exact, where a fit
    # takes about 2 s; at 150 + 150 the exact fit takes ~10 s and at 300 + 300 about a minute.
    auto_frames: int = 120
    # K_mm's jitter (added to its diagonal; a constant, so the gradient needs no term for it).
    # The inducing inputs are distinct latents, so K_mm is invertible in exact arithmetic, but on
    # a still stretch of a clip neighbouring latents nearly coincide and K_mm's smallest
    # eigenvalues fall to round-off; 1e-6 (GPy's jitter scale) of the kernels' O(1) amplitude
    # keeps its Cholesky factor usable and is far below any noise variance (>= 1e-3 within
    # fit.bounds).
    jitter: float = 1e-6
    # Every sequence keeps at least its first and last frame as inducing inputs.
    min_per_sequence: int = 2


SPARSE = SparseParams()


def inducing_count(approximation: str, inducing: int, n: int) -> int | None:
    """How many inducing latents a fit of n frames uses under fit.approximation (exact, sparse,
    auto) and fit.inducing, or None for the exact objective: exact always; sparse unless
    inducing >= n (the inducing latents would be all of them: that is the exact fit, slower);
    auto as sparse above SPARSE.auto_frames frames, else exact."""
    if approximation not in ("exact", "sparse", "auto"):
        raise ValueError(f"unknown approximation {approximation!r}")
    if approximation == "exact" or int(inducing) >= n:
        return None
    if approximation == "auto" and n <= SPARSE.auto_frames:
        return None
    return int(inducing)


def inducing_rows(n: int, starts: Sequence[int], m: int) -> np.ndarray:
    """The rows of X [n, q] that serve as inducing inputs: m of them (one more or less where the
    shares round so), shared out over the sequences in proportion to their lengths (at least
    SPARSE.min_per_sequence each, at most all of a sequence's frames), evenly spaced in time
    within each, its first and last frame included. Sorted, distinct. All n rows if m >= n."""
    _, _, s = dynamics_indices(n, starts)
    if m >= n:
        return np.arange(n)
    bounds = np.append(s, n)
    lengths = np.diff(bounds)
    share = np.maximum(np.minimum(np.round(m * lengths / n).astype(int), lengths),
                       np.minimum(SPARSE.min_per_sequence, lengths))
    rows = [np.unique(np.round(np.linspace(b, b + ln - 1, k)).astype(np.intp))
            for b, ln, k in zip(bounds[:-1], lengths, share)]
    return np.concatenate(rows)


def dtc_term(kern: Kernel, params: np.ndarray, X: np.ndarray, rows: np.ndarray, R: np.ndarray,
             skip: np.ndarray | None = None, c: np.ndarray | None = None, rr: np.ndarray | None = None,
             r2: np.ndarray | None = None, work: dict | None = None, want_cr: bool = False):
    """One GP's DTC term (module docstring) -> (L, u, CR, g_params, gX).

    The GP's inputs are the rows of X [N, q] not in `skip` (n of them), its inducing inputs
    Z = X[rows] [M, q]. R [N, P] holds the targets on the input rows and zeros on the skipped
    ones; c [P] column weights (None = 1); rr [P] = sum_i R_ij^2, r2 = sq_dists(X, Z) [N, M]
    and `work` (C-ordered [N, M] arrays "E", "K", "H", "HE", overwritten) if the caller has
    them. u [P] = r_m^T C^-1 r_m (L's data part is 1/2 c.u); CR = C^-1 R [N, P] on the input
    rows if want_cr, else None (dL/dR = CR * c; the skipped rows are meaningless); g_params = dL/dparams (the noise
    through s2 included); gX [N, q] = dL/dX through both the inputs and the inducing inputs.

    Both kernel matrices are rows of one cross-kernel K_xz = k(X, Z) [N, M]: K_nm is K_xz
    without the skipped rows (so K_mn K_nm = K_xz^T K_xz less their outer products, and
    K_mn R = K_xz^T R), K_mm = K_xz[rows] (+ jitter), and their gradients add into one
    dL/dK_xz and one Kernel.cross_grads call. Everything follows from b = A^-1 K_mn R [M, P]:
    C^-1 R = (R - K_nm b) / s2, and C^-1 K_nm = K_nm A^-1 K_mm, so K_mn C^-1 R = K_mm b and
    u = (rr - sum (K_mn R) * b) / s2. With G = dL/dC = 1/2 (P C^-1 - C^-1 R diag(c) R^T C^-1),
    never formed:
        dL/dK_nm = 2 G K_nm K_mm^-1 = K_nm (P A^-1 + b c b^T / s2) - R (c b^T) / s2
        dL/dK_mm = -K_mm^-1 K_mn G K_nm K_mm^-1 = -1/2 (P (K_mm^-1 - s2 A^-1) - b c b^T)
        dL/ds2   = tr G = 1/2 (P ((n - M)/s2 + tr(A^-1 K_mm)) - sum_m c_m |C^-1 r_m|^2)
    with |C^-1 r_m|^2 = (rr_m - 2 (K_mn r_m).b_m + b_m^T (A - s2 K_mm) b_m) / s2^2. The only
    O(N M P) products are K_mn R and R (c b^T); the rest is O(N M^2) or smaller.
    """
    N, P = R.shape
    M = len(rows)
    skip = np.zeros(0, dtype=np.intp) if skip is None else skip
    n = N - len(skip)
    work = work or {}
    cw = np.ones(P) if c is None else np.asarray(c, dtype=np.float64)
    rr = np.einsum("ij,ij->j", R, R) if rr is None else rr
    s2 = float(kern.noise_variance(params))
    Kxz, cache = kern.cross_parts(X, X[rows], params, r2, out=work)
    Kmm = Kxz[rows]
    Kmm = 0.5 * (Kmm + Kmm.T)            # exactly symmetric (the cross route rounds each side)
    add_diag(Kmm, SPARSE.jitter)
    KK = matmul(Kxz.T, Kxz)                                   # K_mn K_nm = A - s2 K_mm
    if len(skip):
        Ks = Kxz[skip]
        KK = matmul(Ks.T, Ks, out=KK, alpha=-1.0, beta=1.0)
    cm, ca = chol(Kmm.copy()), chol(KK + s2 * Kmm)
    logdets = logdet(ca) - logdet(cm)
    Ainv, Kmm_inv = chol_inv(ca), chol_inv(cm)                # [M, M], M^3 (no solves by n)
    KmnR = matmul(Kxz.T, R)                                   # [M, P] (R is 0 on skipped rows)
    b = matmul(Ainv, KmnR)
    Kb = np.einsum("ij,ij->j", KmnR, b)
    u = (rr - Kb) / s2
    L = 0.5 * P * ((n - M) * np.log(s2) + logdets) + 0.5 * float(cw @ u)

    bc = b * cw
    bcb = matmul(bc, b.T)                                     # b diag(c) b^T [M, M]
    H = matmul(Kxz, P * Ainv + bcb / s2, out=work.get("H"))
    H = matmul(R, bc.T, out=H, alpha=-1.0 / s2, beta=1.0)     # dL/dK_nm on the input rows
    H[skip] = 0.0
    H[rows] += -0.5 * (P * (Kmm_inv - s2 * Ainv) - bcb)      # + dL/dK_mm (rows hold no repeats)
    v2 = (rr - 2.0 * Kb + np.einsum("ij,ij->j", b, matmul(KK, b))) / s2**2
    g_s2 = 0.5 * (P * ((n - M) / s2 + float(np.sum(Ainv * Kmm))) - float(cw @ v2))

    CR = (R - matmul(Kxz, b)) / s2 if want_cr else None
    g_params, gX, gZ = kern.cross_grads(H, cache, params)
    gX[rows] += gZ
    g_params += g_s2 * kern.noise_variance_grad(params)
    return L, u, CR, g_params, gX


class SparseGPDMObjective(GPDMObjective):
    """The GPDM objective with both GPs under DTC on `inducing` inducing inputs (module
    docstring); the same interface as GPDMObjective (pack, unpack, value, value_and_grad,
    log_value_and_grad), so GPDM.fit optimises either. ``rows`` are the inducing rows of X."""

    def __init__(self, Y: np.ndarray, starts: Sequence[int], inducing: int, lam: float = 1.0,
                 kappa: float = 1e3, dynamics_kernel: str | Kernel = DEFAULT_DYNAMICS,
                 observation_kernel: str | Kernel = DEFAULT_OBSERVATION):
        # No [N, N] work arrays: nothing of that size is formed here.
        self._set_data(Y, starts, lam, kappa, dynamics_kernel, observation_kernel)
        if int(inducing) < 1:
            raise ValueError(f"inducing must be a positive count, got {inducing}")
        self.inducing = int(inducing)
        self.rows = inducing_rows(self.N, self.starts, self.inducing)
        self._rr = np.einsum("ij,ij->j", self.Y, self.Y)       # |y_m|^2, fixed
        # each sequence's last row: not a dynamics input (no successor in its sequence)
        self.last = np.setdiff1d(np.arange(self.N), self.in_idx)
        # [N, M] work arrays, reused by every evaluation (see Kernel.cross_parts)
        M = len(self.rows)
        self._work = {k: np.empty((self.N, M)) for k in ("r2", "E", "K", "H", "HE")}

    def value(self, X, alpha, beta, w) -> float:
        return self.value_and_grad(X, alpha, beta, w)[0]

    def value_and_grad(self, X, alpha, beta, w):
        """(L, dL/dX [N, q], dL/dalpha [A], dL/dbeta [B], dL/dw [D]) of the DTC objective."""
        X, alpha, beta, w = self._check(X, alpha, beta, w)
        N = self.N
        r2 = sq_dists(X, X[self.rows], out=self._work["r2"])   # one [N, M] set for both GPs
        work = self._work

        # ---- L_Y: the D outputs y_m, weights w_m^2, sharing C_Y
        L_Y, u, _, g_beta, gX = dtc_term(self.obs, beta, X, self.rows, self.Y, None, w * w, self._rr, r2, work)
        L_Y -= N * np.log(w).sum()
        g_w = w * u - N / w

        # ---- L_X: dynamics x_t -> x_t+1 within sequences, plus start priors. The inputs are
        # X_in = X[in_idx], i.e. every row but each sequence's last; R holds X_out on them.
        Xs = X[self.starts]
        L_X = 0.5 * float(np.sum(Xs * Xs))
        g_alpha = np.zeros(self.dyn.n_params)
        if self.out_idx.size:
            R = np.zeros_like(X)
            R[self.in_idx] = X[self.out_idx]
            L_d, _, CR, g_alpha, gX_dyn = dtc_term(self.dyn, alpha, X, self.rows, R, self.last, r2=r2, work=work,
                                                   want_cr=True)
            L_X += L_d
            gX_dyn[self.out_idx] += CR[self.in_idx]
        else:
            gX_dyn = np.zeros_like(X)
        gX_dyn[self.starts] += Xs

        L_p = np.log(alpha).sum() + np.log(beta).sum() + (w @ w) / (2.0 * self.kappa**2)
        lam = self.lam
        gX += lam * gX_dyn
        return (float(L_Y + lam * L_X + L_p), gX, lam * g_alpha + 1.0 / alpha, g_beta + 1.0 / beta,
                g_w + w / self.kappa**2)
