"""The GPDM kernels (docs/method.md section 2), by name.

``KERNELS`` maps a config name (``fit.observation_kernel``, ``fit.dynamics_kernel``) to a
``Kernel`` subclass (the interface is in ``base``). Adding a kernel = one module here with its
class and one line in ``KERNELS``; the objective, the config check and the tests in
tests/models read the registry, so nothing else changes.

``dyn_kernel`` is the earlier functional form of the default dynamics kernel, kept for the
naive-loop test written against it.
"""

from __future__ import annotations

import numpy as np

from .base import Kernel, add_diag, inner, matmul, rbf, rbf_grad_x, sq_dists
from .rbf import RBF
from .rbf_linear import RBFLinear

KERNELS: dict[str, type[Kernel]] = {
    RBF.name: RBF,
    RBFLinear.name: RBFLinear,
}

DEFAULT_OBSERVATION = RBF.name      # K_Y: beta = (beta_1, beta_2)
DEFAULT_DYNAMICS = RBFLinear.name   # K_X: alpha = (alpha_1..alpha_4)

# The fit config key naming each of the GPDM's two kernels: (its parameter group, its default).
KERNEL_KEYS = {"dynamics_kernel": ("alpha", DEFAULT_DYNAMICS), "observation_kernel": ("beta", DEFAULT_OBSERVATION)}

__all__ = ["KERNELS", "KERNEL_KEYS", "DEFAULT_DYNAMICS", "DEFAULT_OBSERVATION", "Kernel", "RBF", "RBFLinear",
           "add_diag", "dyn_kernel", "get_kernel", "inner", "matmul",
           "rbf", "rbf_grad_x", "sq_dists"]


def get_kernel(kernel: str | Kernel) -> Kernel:
    """The kernel registered as `kernel` (an instance is returned as it is); ValueError if none."""
    if isinstance(kernel, Kernel):
        return kernel
    try:
        return KERNELS[kernel]()
    except (KeyError, TypeError):
        raise ValueError(f"unknown kernel {kernel!r} (known: {', '.join(KERNELS)})") from None


def dyn_kernel(X_in: np.ndarray, alpha: np.ndarray, out: dict | None = None) -> tuple[np.ndarray, ...]:
    """The default K_X on X_in [M, q] -> (K_X, E, r2, lin), each [M, M].

    out: optional (K, E, GE) buffers [M, M]; r2 and lin are computed apart (the kernel's
    gradients no longer read them).
    """
    names = RBFLinear.buffer_names
    K, cache = RBFLinear().K(X_in, alpha, out=None if out is None else dict(zip(names, out)))
    return K, cache["E"], sq_dists(X_in), matmul(X_in, X_in.T)
