"""The paper's latent-space baselines (section 4): LI and RI.

a [q] is A's last latent, b [q] B's first, d = b - a, and the n transition latents sit at
t_i = i / (n+1), i = 1..n, strictly between a and b (neither end is repeated).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def step_fractions(n: int) -> np.ndarray:
    """t_i = i / (n+1), i = 1..n, as an array [n]."""
    if n < 1:
        raise ValueError(f"the number of transition frames must be >= 1, got {n}")
    return np.arange(1, n + 1) / (n + 1)


def linear_path(a: ArrayLike, b: ArrayLike, n: int) -> np.ndarray:
    """LI (linear initialisation): x'_i = a + t_i d, as an array [n, q]."""
    a = np.asarray(a, dtype=float)
    d = np.asarray(b, dtype=float) - a
    return a + step_fractions(n)[:, None] * d


def random_path(a: ArrayLike, b: ArrayLike, n: int, seed: int | None = 0) -> np.ndarray:
    """RI (random initialisation): n latents [n, q] uniform in the axis-aligned box [a, b].

    Drawn with ``numpy.random.default_rng(seed)`` so a run repeats, then sorted by their
    projection on d so the path moves forward from a to b rather than jumping back and forth.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if n < 1:
        raise ValueError(f"the number of transition frames must be >= 1, got {n}")
    rng = np.random.default_rng(seed)
    x = np.minimum(a, b) + rng.random((n, a.size)) * np.abs(b - a)
    # A stable sort keeps the draw order for ties (e.g. d = 0), so the result stays deterministic.
    order = np.argsort((x - a) @ (b - a), kind="stable")
    return x[order]
