"""Central finite differences, the reference every analytic gradient in tests/models is checked against."""

import numpy as np


def central_fd(f, x, h=1e-6):
    """d f / d x [x.shape] of a scalar function f by central differences of step h."""
    g = np.zeros_like(x)
    for i in np.ndindex(x.shape):
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        g[i] = (f(xp) - f(xm)) / (2 * h)
    return g
