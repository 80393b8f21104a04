"""The two GPDM kernels (docs/method.md section 2) and the pieces their gradients need.

Observation kernel on the latents X [N, q], hyperparameters beta = (beta_1, beta_2):

    K_Y[i, j] = exp(-beta_1/2 |x_i - x_j|^2) + delta_ij / beta_2

Dynamics kernel on the predecessors X_in [M, q], hyperparameters alpha = (alpha_1..alpha_4):

    K_X[i, j] = alpha_1 exp(-alpha_2/2 |x_i - x_j|^2) + alpha_3 x_i^T x_j + delta_ij / alpha_4

The gradient code needs the noise-free parts too (RBF factor, squared distances, Gram matrix),
so the builders return them next to the kernel instead of recomputing. ``out`` buffers let the
objective reuse its [N, N] work arrays: a fresh 0.5 MB array per step costs page faults that,
at N = 240, are as expensive as the arithmetic. Cross-kernels have no noise term (noise belongs
to a training point, not to a pair of points) and serve prediction.

Products go through ``matmul``/``inner`` (scipy's BLAS), not numpy's ``@``: numpy and scipy
wheels ship separate OpenBLAS copies with separate thread pools, and alternating them (scipy's
Cholesky, then numpy's GEMM) makes the idle pool spin against the busy one; on a 2-core machine
that cost ~8 ms per switch. One library for all BLAS/LAPACK in the loop avoids it.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import blas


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
    return float(blas.ddot(np.ravel(A), np.ravel(B)))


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


def obs_kernel(X: np.ndarray, beta, out=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """K_Y for latents X [N, q] -> (K_Y, E, r2), each [N, N].

    E = exp(-beta_1/2 r2), so dK_Y/dbeta_1 = -r2/2 * E and dK_Y/dbeta_2 = -I / beta_2^2.
    out: optional (K, E, r2) buffers [N, N].
    """
    Kb, Eb, rb = out if out is not None else (None, None, None)
    r2 = sq_dists(X, out=rb)
    E = rbf(r2, beta[0], out=Eb)
    if Kb is None:
        K = E.copy()
    else:
        K = Kb
        np.copyto(K, E)
    return add_diag(K, 1.0 / beta[1]), E, r2


def dyn_kernel(X_in: np.ndarray, alpha, out=None) -> tuple[np.ndarray, ...]:
    """K_X for the dynamics inputs X_in [M, q] -> (K_X, E, r2, lin), each [M, M].

    E = exp(-alpha_2/2 r2) (without alpha_1), lin = X_in X_in^T, so dK/dalpha_1 = E,
    dK/dalpha_2 = -alpha_1 r2/2 * E, dK/dalpha_3 = lin, dK/dalpha_4 = -I / alpha_4^2.
    out: optional (K, E, r2, lin, scratch) buffers [M, M].
    """
    Kb, Eb, rb, lb, sb = out if out is not None else (None,) * 5
    lin = matmul(X_in, X_in.T, out=lb)
    r2 = sq_dists(X_in, out=rb)
    E = rbf(r2, alpha[1], out=Eb)
    K = np.multiply(E, alpha[0], out=Kb)
    K += np.multiply(lin, alpha[2], out=sb)
    return add_diag(K, 1.0 / alpha[3]), E, r2, lin


def obs_cross(X: np.ndarray, Xnew: np.ndarray, beta) -> np.ndarray:
    """k_Y(X, Xnew) = exp(-beta_1/2 |x_i - x*_j|^2): X [N, q], Xnew [M, q] -> [N, M]."""
    return rbf(sq_dists(X, Xnew), beta[0])


def rbf_grad_x(X: np.ndarray, GE: np.ndarray, gamma: float) -> np.ndarray:
    """d/dX of sum_ij G_ij E_ij for E = exp(-gamma/2 r2) on X [N, q], G symmetric -> [N, q].

    GE = G * E elementwise [N, N]. dE_ij/dx_i = -gamma (x_i - x_j) E_ij and x_i appears as both
    row and column (factor 2), so the gradient is
        -2 gamma (diag(GE 1) X - GE X)
    O(N^2 q): one row sum and one [N, N] x [N, q] product, no [N, N, q] array.
    """
    return -2.0 * gamma * (GE.sum(axis=1)[:, None] * X - matmul(GE, X))
