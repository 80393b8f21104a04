"""Cholesky helpers of the GPDM objective and map: factor, log-determinant and inverse in place.

They call LAPACK through scipy, like the kernels' products (see kernels.base for why one BLAS).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import blas, lapack

from .kernels import matmul


def chol(K: np.ndarray) -> np.ndarray:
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


def logdet(c: np.ndarray) -> float:
    """ln|K| = 2 sum ln diag(L) from the Cholesky factor L."""
    return 2.0 * float(np.log(np.diagonal(c)).sum())


POTRI_MIN = 100  # below this size invert via trtri + GEMM (see chol_inv)


def chol_inv(c: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """K^-1 [n, n] from the factor c of chol (c is overwritten); out: C-ordered buffer.

    G = dL/dK needs all of K^-1. LAPACK potri forms it from L in n^3/3 multiply-adds, a third
    of cho_solve(c, I), and fills the lower triangle; the upper is the zero chol left there, so
    the full inverse is c + c^T with the diagonal counted once. For small n, L^-1 (trtri) then
    L^-T L^-1 in one GEMM is twice as fast and avoids OpenBLAS's threaded lauum, which on a
    loaded 2-core machine stalls for milliseconds even at n = 20.
    """
    n = c.shape[0]
    if n < POTRI_MIN:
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


def chol_inv_lower(c: np.ndarray) -> np.ndarray:
    """K^-1 from the factor c of chol (overwritten), Fortran-ordered, only its LOWER triangle set.

    For the objective, which reads K^-1 through symmetric BLAS (symm, syrk), so the mirror pass
    of chol_inv is not needed. Same two routes by size as chol_inv (syrk forms L^-T L^-1 for
    small n, in half a GEMM).
    """
    n = c.shape[0]
    if n < POTRI_MIN:
        Li, info = lapack.dtrtri(c, lower=1, overwrite_c=1)
        if info != 0:
            raise np.linalg.LinAlgError(f"trtri failed (info={info})")
        return blas.dsyrk(1.0, Li, trans=1, lower=1)
    inv, info = lapack.dpotri(c, lower=1, overwrite_c=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"potri failed (info={info})")
    return inv
