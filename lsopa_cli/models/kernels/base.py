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


def add_diag(K: np.ndarray, value: float) -> np.ndarray:
    """K += value * I in place (a strided view of the diagonal, no [N, N] identity)."""
    i = np.arange(K.shape[0])
    K[i, i] += value
    return K


def scaled_sq_dists(X: np.ndarray, scale: float, out: np.ndarray | None = None) -> np.ndarray:
    """scale * r2 on the centred X [N, q] as one GEMM (see sq_dists), for a kernel's exponent.

    Folding the scale into the GEMM saves a pass over [N, N]; centring (r2 does not depend on
    the origin) keeps |x|^2 small, so less is cancelled. The symmetric case's diagonal is 0 and
    the sign is clipped as in sq_dists (scale < 0: the result is clipped at 0 from above).
    """
    Xc = X - X.mean(axis=0)
    n2 = np.einsum("ij,ij->i", Xc, Xc)
    Aa = np.column_stack([Xc, n2, np.ones(len(X))])
    Ba = np.column_stack([-2.0 * scale * Xc, np.full(len(X), scale), scale * n2])
    r = matmul(Aa, Ba.T, out=out)
    (np.minimum if scale < 0 else np.maximum)(r, 0.0, out=r)
    np.fill_diagonal(r, 0.0)
    return r


EXP_BLOCK = 32  # rows per exp call in exp_upper: 1/2 + 16/N of the matrix, N/32 calls


def exp_upper(A: np.ndarray, triangle: bool = True) -> np.ndarray:
    """exp(A) in place on the C-ordered square A; with ``triangle`` only where column >= row
    (rounded out to row blocks), the other entries are left as they are.

    exp is the costliest elementwise step of the fit (about 5 ns an entry here, as much as a
    Cholesky at N = 240), and the objective reads K and E through one triangle only
    (chol, symm), so half of it is enough there.
    """
    if not triangle:
        return np.exp(A, out=A)
    n = A.shape[0]
    for i in range(0, n, EXP_BLOCK):
        blk = A[i:i + EXP_BLOCK, i:]
        np.exp(blk, out=blk)
    return A


def as_order_of(E: np.ndarray, G: np.ndarray) -> np.ndarray:
    """The symmetric E as a view in G's memory order (E.T is E), so E * G runs contiguously."""
    return E.T if G.flags.f_contiguous and not G.flags.c_contiguous else E


def sym_matmul(G: np.ndarray, B: np.ndarray) -> np.ndarray:
    """G [n, n] @ B [n, k] for a symmetric G of which only the lower triangle of the
    Fortran-ordered array (G itself, or G.T of a C-ordered G) is read (BLAS symm)."""
    a = G if G.flags.f_contiguous else G.T
    return (_blas or _scipy_blas()).dsymm(1.0, a, np.asfortranarray(B), lower=1)


def hadamard(E: np.ndarray, G: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """G * E elementwise for a symmetric E, in G's memory order; out: a C-ordered [n, n] buffer."""
    if out is not None and G.flags.f_contiguous and not G.flags.c_contiguous:
        out = out.T
    return np.multiply(as_order_of(E, G), G, out=out)


def rbf_moments(GE: np.ndarray, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(s = GE 1 [N], GE Xc - s * Xc [N, q], sum_ij GE_ij r2_ij) for GE = G * E, G symmetric as
    read by sym_matmul, Xc = X centred. d/dX sum GE_ij E_ij = 2 gamma (GE Xc - s * Xc) for
    E = exp(-gamma/2 r2) (rbf_grad_x; the origin cancels).

    One symm with [Xc, 1] gives the row sums and the product the X gradient needs, and the r2
    contraction follows without reading r2: sum_ij GE_ij (|x_i|^2 + |x_j|^2 - 2 x_i.x_j) =
    2 s.|x|^2 - 2 sum_i x_i.(GE X)_i (GE symmetric; any origin, the centred one cancels least).
    """
    Xc = X - X.mean(axis=0)
    P = sym_matmul(GE, np.column_stack([Xc, np.ones(len(X))]))
    s, GX = P[:, -1], P[:, :-1]
    r2_dot = 2.0 * (s @ np.einsum("ij,ij->i", Xc, Xc) - float(np.sum(Xc * GX)))
    return s, GX - s[:, None] * Xc, r2_dot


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
