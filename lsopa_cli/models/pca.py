"""PCA for the initial GPDM latents (docs/method.md section 1), sklearn-style.

    Y [N, D]  ->  Z = (Y - mean_) components_^T  [N, q]      (transform)
    Z [N, q]  ->  Z components_ + mean_          [N, D]      (inverse_transform)

components_ [q, D] are the right singular vectors of the centred data, ordered by decreasing
variance. An eigenvector's sign is arbitrary (LAPACK may flip it between builds or thread
counts), so each component is flipped to make its largest-|loading| entry positive: the same
data then always gives the same latents, and runs repeat.
"""

from __future__ import annotations

import numpy as np

from .validation import NotFittedError, check_is_fitted

__all__ = ["PCA", "NotFittedError", "check_is_fitted"]


class PCA:
    """Principal component analysis by SVD.

    Learned state (after fit): mean_ [D], components_ [q, D], explained_variance_ [q]
    (sample variance along each component, ddof = 1), explained_variance_ratio_ [q],
    singular_values_ [q], n_components_.
    """

    def __init__(self, n_components: int | None = None):
        self.n_components = n_components

    def fit(self, Y: np.ndarray) -> PCA:
        """Learn mean and components from Y [N, D]; returns self."""
        Y = np.asarray(Y, dtype=np.float64)
        if Y.ndim != 2 or Y.shape[0] < 2:
            raise ValueError(f"PCA needs Y [N >= 2, D], got shape {Y.shape}")
        n, d = Y.shape
        q = min(n, d) if self.n_components is None else int(self.n_components)
        if not 1 <= q <= min(n, d):
            raise ValueError(f"n_components must be in 1..{min(n, d)}, got {self.n_components}")
        self.mean_ = Y.mean(axis=0)
        _, s, Vt = np.linalg.svd(Y - self.mean_, full_matrices=False)
        Vt = Vt[:q]
        # Deterministic signs: largest-|loading| entry of every component positive.
        big = np.argmax(np.abs(Vt), axis=1)
        Vt *= np.sign(Vt[np.arange(q), big])[:, None]
        total_var = (s**2).sum() / (n - 1)
        self.components_ = Vt
        self.singular_values_ = s[:q]
        self.explained_variance_ = s[:q] ** 2 / (n - 1)
        self.explained_variance_ratio_ = (
            self.explained_variance_ / total_var if total_var > 0 else np.zeros(q)
        )
        self.n_components_ = q
        return self

    def transform(self, Y: np.ndarray) -> np.ndarray:
        """Y [M, D] -> latents [M, q]."""
        check_is_fitted(self)
        return (np.asarray(Y, dtype=np.float64) - self.mean_) @ self.components_.T

    def fit_transform(self, Y: np.ndarray) -> np.ndarray:
        """fit(Y) then transform(Y)."""
        return self.fit(Y).transform(Y)

    def inverse_transform(self, Z: np.ndarray) -> np.ndarray:
        """Latents Z [M, q] -> Y [M, D] (exact when q equals the rank of the centred data)."""
        check_is_fitted(self)
        return np.asarray(Z, dtype=np.float64) @ self.components_ + self.mean_
