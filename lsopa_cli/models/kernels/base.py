"""What every GPDM kernel shares: the BLAS helpers of the fit's hot loop and the Kernel interface.

Products go through ``matmul``/``inner`` (scipy's BLAS), not numpy's ``@``: numpy and scipy
wheels ship separate OpenBLAS copies with separate thread pools, and alternating them (scipy's
Cholesky, then numpy's GEMM) makes the idle pool spin against the busy one; on a 2-core machine
that cost ~8 ms per switch. One library for all BLAS/LAPACK in the loop avoids it.

``out`` buffers let the objective reuse its [N, N] work arrays: a fresh 0.5 MB array per step
costs page faults that, at N = 240, are as expensive as the arithmetic. A kernel says which
buffers it wants (``Kernel.buffers``) and fills them in ``Kernel.K``.
"""

from __future__ import annotations

import numpy as np

_blas = None


def _scipy_blas():
    """scipy.linalg.blas, imported on first use: the kernel registry is read by the config check
    of every command, and scipy.linalg alone would double `lsopa --version`'s start-up."""
    global _blas
    if _blas is None:
        from scipy.linalg import blas
        _blas = blas
    return _blas


def _fortran(P: np.ndarray) -> tuple[np.ndarray, int]:
    """P as a BLAS operand without a copy: (P, no-transpose) if Fortran-ordered, else (P^T, T)."""
    if P.flags.f_contiguous:
        return P, 0
    return P.T, 1  # P.T of a C-ordered array is Fortran-ordered


def matmul(A, B, out=None, alpha: float = 1.0, beta: float = 0.0) -> np.ndarray:
    """alpha A [m, k] @ B [k, n] (+ beta out) -> [m, n] via scipy's dgemm.

    out: a C-ordered [m, n] buffer, overwritten (with beta != 0 it is also an input, the GEMM
    update C <- alpha A B + beta C). Computed as (B^T A^T)^T so C-ordered operands and result
    need no copies.
    """
    blas = _blas or _scipy_blas()
    b, tb = _fortran(B.T)
    a, ta = _fortran(A.T)
    if out is None:
        return blas.dgemm(alpha, b, a, trans_a=tb, trans_b=ta).T
    r = blas.dgemm(alpha, b, a, beta=beta, c=out.T, trans_a=tb, trans_b=ta, overwrite_c=1)
    if not np.shares_memory(r, out):  # out was not C-contiguous: f2py wrote to a copy
        out[...] = r.T
    return out


def inner(A: np.ndarray, B: np.ndarray) -> float:
    """sum_ij A_ij B_ij (Frobenius inner product) of two equally shaped C-ordered arrays."""
    return float((_blas or _scipy_blas()).ddot(np.ravel(A), np.ravel(B)))


def sq_dists(A: np.ndarray, B: np.ndarray | None = None, out: np.ndarray | None = None) -> np.ndarray:
    """Squared distances r2[i, j] = |a_i - b_j|^2: A [N, q], B [M, q] (default A) -> [N, M].

    |a|^2 + |b|^2 - 2 a^T b as ONE GEMM, [a, |a|^2, 1] [-2b, 1, |b|^2]^T (no [N, M, q]
    temporary, no broadcast passes). Round-off can make it slightly negative, so it is clipped
    at 0, and the diagonal of the symmetric case is set to exactly 0.
    """
    sym = B is None
    B = A if sym else B
    Aa = np.column_stack([A, np.einsum("ij,ij->i", A, A), np.ones(len(A))])
    Ba = np.column_stack([-2.0 * B, np.ones(len(B)), np.einsum("ij,ij->i", B, B)])
    r2 = matmul(Aa, Ba.T, out=out)
    np.maximum(r2, 0.0, out=r2)
    if sym:
        np.fill_diagonal(r2, 0.0)
    return r2


def rbf(r2: np.ndarray, gamma: float, out: np.ndarray | None = None) -> np.ndarray:
    """exp(-gamma/2 r2), elementwise, same shape as r2."""
    E = np.multiply(r2, -0.5 * gamma, out=out)
    return np.exp(E, out=E)


def diagonal_view(A: np.ndarray) -> np.ndarray:
    """The square A's diagonal as a writable strided view (no index arrays); A contiguous."""
    if not (A.flags.c_contiguous or A.flags.f_contiguous):
        raise ValueError("diagonal_view needs a contiguous array")
    return A.reshape(-1, order="C" if A.flags.c_contiguous else "F")[::A.shape[0] + 1]


def add_diag(K: np.ndarray, value: float) -> np.ndarray:
    """K += value * I in place (a strided view of the diagonal, no [N, N] identity)."""
    if K.flags.c_contiguous or K.flags.f_contiguous:
        diagonal_view(K)[:] += value
    else:
        i = np.arange(K.shape[0])
        K[i, i] += value
    return K


def scaled_sq_dists(X: np.ndarray, scale: float, out: np.ndarray | None = None):
    """(scale * r2 [N, N], Xa) on X [N, q] as one GEMM (see sq_dists), for a kernel's exponent.

    Xa = [Xc, 1, |Xc|^2] [N, q + 2], Fortran-ordered, Xc = X centred: r2 does not depend on the
    origin, and centring keeps |x|^2 small, so less is cancelled. Xa[:, :q + 1] is the operand
    rbf_moments needs, so kernels keep Xa for the gradients. Folding the scale into the GEMM
    saves a pass over [N, N]. The diagonal is 0 and the sign clipped as in sq_dists.
    """
    n, q = X.shape
    Xa = np.empty((n, q + 2), order="F")
    Xc = np.subtract(X, X.sum(axis=0) * (1.0 / n), out=Xa[:, :q])
    Xa[:, q] = 1.0
    n2 = np.einsum("ij,ij->i", Xc, Xc, out=Xa[:, q + 1])
    Ba = np.empty((n, q + 2), order="F")
    np.multiply(Xc, -2.0 * scale, out=Ba[:, :q])
    np.multiply(n2, scale, out=Ba[:, q])
    Ba[:, q + 1] = scale
    r = matmul(Xa, Ba.T, out=out)
    (np.minimum if scale < 0 else np.maximum)(r, 0.0, out=r)
    diagonal_view(r)[:] = 0.0
    return r, Xa


TRI_BLOCK = 32  # rows per block of tri_blocks: 1/2 + 16/N of the matrix, N/32 numpy calls


def tri_blocks(n: int, triangle: bool) -> list[tuple[slice, slice]]:
    """(rows, columns) blocks covering where column >= row of an [n, n] array (rounded out to
    row blocks), or the whole array if not ``triangle``.

    exp is the costliest elementwise step of the fit (about 5 ns an entry here, as much as a
    Cholesky at N = 240), and the objective reads K and E through one triangle only (chol,
    symm), so the kernels' exp runs on these blocks there. Cheap passes (copy, scale, G * E)
    stay whole: a numpy call per block costs more than the half they would save.
    """
    if not triangle:
        return [(slice(0, n), slice(0, n))]
    return [(slice(i, i + TRI_BLOCK), slice(i, n)) for i in range(0, n, TRI_BLOCK)]


def as_order_of(E: np.ndarray, G: np.ndarray) -> np.ndarray:
    """The symmetric E as a view in G's memory order (E.T is E), so E * G runs contiguously."""
    return E.T if G.flags.f_contiguous and not G.flags.c_contiguous else E


def sym_matmul(G: np.ndarray, B: np.ndarray) -> np.ndarray:
    """G [n, n] @ B [n, k] for a symmetric G of which only the lower triangle of the
    Fortran-ordered array (G itself, or G.T of a C-ordered G) is read (BLAS symm)."""
    a = G if G.flags.f_contiguous else G.T
    return (_blas or _scipy_blas()).dsymm(1.0, a, np.asfortranarray(B), lower=1)


def sym_update(K: np.ndarray, X: np.ndarray, alpha: float) -> np.ndarray:
    """K += alpha X X^T on the C-ordered K's column >= row only (BLAS syrk into K.T's lower)."""
    r = (_blas or _scipy_blas()).dsyrk(alpha, np.asfortranarray(X), beta=1.0, c=K.T, lower=1, overwrite_c=1)
    if not np.shares_memory(r, K):
        raise RuntimeError("syrk did not update K in place")
    return K


def hadamard(E: np.ndarray, G: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """G * E elementwise for a symmetric E, in G's memory order; out: a C-ordered [n, n] buffer."""
    if out is not None and G.flags.f_contiguous and not G.flags.c_contiguous:
        out = out.T
    return np.multiply(as_order_of(E, G), G, out=out)


def rbf_moments(GE: np.ndarray, Xa: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(s = GE 1 [N], GE Xc - s * Xc [N, q], sum_ij GE_ij r2_ij) for GE = G * E, G symmetric as
    read by sym_matmul, and Xa = [Xc, 1, |Xc|^2] from scaled_sq_dists (Xc = X centred).
    d/dX sum GE_ij E_ij = 2 gamma (GE Xc - s * Xc) for E = exp(-gamma/2 r2) (rbf_grad_x; the
    origin cancels).

    One symm with [Xc, 1] gives the row sums and the product the X gradient needs, and the r2
    contraction follows without reading r2: sum_ij GE_ij (|x_i|^2 + |x_j|^2 - 2 x_i.x_j) =
    2 s.|x|^2 - 2 sum_i x_i.(GE X)_i (GE symmetric; any origin, the centred one cancels least).
    """
    q = Xa.shape[1] - 2
    Xc = Xa[:, :q]
    P = sym_matmul(GE, Xa[:, :q + 1])
    s, GX = P[:, q], P[:, :q]
    r2_dot = 2.0 * (s @ Xa[:, q + 1] - float(np.einsum("ij,ij->", Xc, GX)))
    GX -= s[:, None] * Xc
    return s, GX, r2_dot


def rbf_grad_x(X: np.ndarray, GE: np.ndarray, gamma: float) -> np.ndarray:
    """d/dX of sum_ij G_ij E_ij for E = exp(-gamma/2 r2) on X [N, q], G symmetric -> [N, q].

    GE = G * E elementwise [N, N]. dE_ij/dx_i = -gamma (x_i - x_j) E_ij and x_i appears as both
    row and column (factor 2), so the gradient is
        -2 gamma (diag(GE 1) X - GE X)
    O(N^2 q): one row sum and one [N, N] x [N, q] product, no [N, N, q] array.
    """
    return -2.0 * gamma * (GE.sum(axis=1)[:, None] * X - matmul(GE, X))


class Kernel:
    """A GPDM covariance k(x, x'; params) + delta / noise precision, with its gradients.

    Subclasses set ``name`` (the registry key), ``param_names`` (``n_params`` follows),
    ``presets`` (the parameters a fit starts from, and holds with ``fit.kernels: fixed``, when
    the config chooses this kernel without giving them) and ``buffer_names`` (the [n, n] work
    arrays ``K`` may fill), and implement the methods below.
    All parameters are positive (the fit works on their logs). Kernels hold no state: the
    parameters are passed in, so one instance serves every model.
    """

    name: str = ""
    param_names: tuple[str, ...] = ()
    presets: tuple[float, ...] = ()
    n_params: int = 0
    buffer_names: tuple[str, ...] = ("K",)
    default_bounds: tuple[float, float] = (1e-6, 1e6)  # the reference code's box, natural units

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        cls.n_params = len(cls.param_names)

    def buffers(self, n: int) -> dict[str, np.ndarray]:
        """Work arrays for ``K(X [n, q], ..., out=...)``, allocated once per objective."""
        return {k: np.empty((n, n)) for k in self.buffer_names}

    def K(self, X, params, out: dict | None = None, triangle: bool = False) -> tuple[np.ndarray, dict]:
        """(K [n, n] with the noise on its diagonal, cache for the gradients) on X [n, q].

        triangle: K (and what ``grads`` reads of the cache) needs to be right only where
        column >= row (the lower triangle of K.T, all that chol and grads read); a kernel may
        then skip the rest.
        """
        raise NotImplementedError

    def cross(self, X, Xnew, params) -> np.ndarray:
        """Noise-free k(X [n, q], Xnew [m, q]) -> [n, m] (noise belongs to a training point)."""
        raise NotImplementedError

    def diag(self, Xnew, params) -> np.ndarray:
        """Noise-free k(x, x) for every row of Xnew [m, q] -> [m]."""
        raise NotImplementedError

    def diag_grad_x(self, x, params) -> np.ndarray:
        """d k(x, x)/dx for one point x [q] -> [q]."""
        raise NotImplementedError

    def noise_variance(self, params) -> float:
        """The variance added on the diagonal of K (the reciprocal noise precision)."""
        raise NotImplementedError

    def param_grad(self, G, cache: dict, params) -> np.ndarray:
        """sum_ij G_ij dK_ij/dparams -> [n_params], for G = dL/dK symmetric [n, n]."""
        raise NotImplementedError

    def x_grad(self, G, cache: dict, params, X) -> np.ndarray:
        """sum_ij G_ij dK_ij/dX -> [n, q], for G = dL/dK symmetric [n, n]."""
        raise NotImplementedError

    def grads(self, G, cache: dict, params, X) -> tuple[np.ndarray, np.ndarray]:
        """(param_grad, x_grad) in one call, the objective's hot path: G = dL/dK symmetric, of
        which a kernel may read only one triangle (the lower one of the Fortran-ordered array,
        see sym_matmul), so the objective never mirrors it. G may be overwritten. Kernels fuse
        the contractions here; this fallback mirrors G and calls the two methods."""
        a = G if G.flags.f_contiguous else G.T
        full = np.tril(a) + np.tril(a, -1).T
        return self.param_grad(full, cache, params), self.x_grad(full, cache, params, X)

    def cross_grad_x(self, X, x, params, k=None) -> np.ndarray:
        """d k(x_i, x)/dx for one point x [q] -> [n, q]; k = cross(X, x[None]) if known."""
        raise NotImplementedError

    # -- the sparse objective's products (models.sparse): noise-free k on two point sets
    def cross_parts(self, A, B, params, r2=None, out=None) -> tuple[np.ndarray, dict]:
        """(k(A [n, q], B [m, q]) noise-free [n, m], cache for cross_grads); r2 = sq_dists(A, B)
        if the caller has it (it is not overwritten); out: C-ordered [n, m] work arrays by name
        ("E", "K", "HE": whichever the kernel uses; see sparse.SparseGPDMObjective), reused
        instead of fresh arrays (a fresh [600, 40] array costs more in page faults than the
        arithmetic done on it)."""
        raise NotImplementedError

    def cross_grads(self, H, cache: dict, params) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For H = dL/dk(A, B) [n, m] (any matrix): (sum_ij H_ij dk_ij/dparams [n_params],
        d/dA [n, q], d/dB [m, q]) of the noise-free kernel of cross_parts."""
        raise NotImplementedError

    def noise_variance_grad(self, params) -> np.ndarray:
        """d noise_variance / d params [n_params]."""
        raise NotImplementedError


def rbf_cross_moments(HE: np.ndarray, A: np.ndarray, B: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """For HE = H * E, E = exp(-gamma/2 |a_i - b_j|^2) [n, m]: (sum_ij HE_ij r2_ij,
    D_A = diag(HE 1) A - HE B [n, q], D_B = diag(HE^T 1) B - HE^T A [m, q]); then
    d/dA sum H E = -gamma D_A and d/dB = -gamma D_B (dE_ij/da_i = -gamma (a_i - b_j) E_ij).
    r2 is never formed: sum HE r2 = s.|a|^2 + t.|b|^2 - 2 sum_i a_i.(HE B)_i."""
    s, t = HE.sum(axis=1), HE.sum(axis=0)
    HB, HA = matmul(HE, B), matmul(HE.T, A)
    r2_dot = s @ np.einsum("ij,ij->i", A, A) + t @ np.einsum("ij,ij->i", B, B) - 2.0 * float(np.sum(A * HB))
    return r2_dot, s[:, None] * A - HB, t[:, None] * B - HA
