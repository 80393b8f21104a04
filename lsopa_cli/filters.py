"""One-dimensional filters on arrays: moving average, moving maximum, Gaussian smoothing, the
distance to the nearest False of a mask, and medians.

Pure numpy, so that a blend does not import scipy.ndimage (with scipy's array-API layer, a
quarter of a second of start-up). Each gives the values scipy.ndimage's filter of the same name
gives, to the last bit, for float64 input: the same edge extension, the same sums in the same
order (tests/test_filters.py checks them against scipy).

Edges: "nearest" repeats the end value (a a a | a b c d | d d d); "reflect" mirrors the line
about its end, the end value included (c b a | a b c d | d c b), again and again for an
extension longer than the line.
"""

from __future__ import annotations

import numpy as np


def _window_extent(size: int) -> tuple[int, int]:
    """Samples before and after the centre in a window of `size` (the extra one of an even
    window goes before)."""
    before = size // 2
    return before, size - before - 1


def _extend(x: np.ndarray, before: int, after: int, mode: str) -> np.ndarray:
    """x [n, ...] extended along axis 0 by `before` and `after` samples."""
    pad = [(before, after)] + [(0, 0)] * (x.ndim - 1)
    if mode == "nearest":
        return np.pad(x, pad, mode="edge")
    if mode == "reflect":
        return np.pad(x, pad, mode="symmetric")
    raise ValueError(f"edge mode {mode!r}: nearest or reflect")


def _lines(x, axis: int) -> tuple[np.ndarray, int]:
    """x as float64 with `axis` moved first, and the axis normalised."""
    x = np.asarray(x, dtype=np.float64)
    axis = axis % x.ndim
    return np.moveaxis(x, axis, 0), axis


def _windowed(x, size, axis: int, mode: str, name: str):
    """(size, the lines [n, ...] along `axis` moved first, that axis, the lines extended for a
    centred window of `size` samples; None for no samples)."""
    size = int(size)
    if size < 1:
        raise ValueError(f"{name}: size >= 1")
    lines, axis = _lines(x, axis)
    if lines.shape[0] == 0:
        return size, lines, axis, None
    before, after = _window_extent(size)
    return size, lines, axis, _extend(lines, before, after, mode)


def uniform_filter1d(x, size: int, axis: int = -1, mode: str = "nearest") -> np.ndarray:
    """Centred moving average of `size` samples along `axis`.

    A running sum: the first window's samples added one by one, then per step the sample that
    enters added and the one that leaves subtracted (their difference first), each output the
    running sum divided by `size`."""
    size, lines, axis, p = _windowed(x, size, axis, mode, "uniform_filter1d")
    if p is None:
        return np.moveaxis(lines.copy(), 0, axis)
    n = lines.shape[0]
    steps = np.empty((n + size,) + lines.shape[1:])
    steps[0] = 0.0
    steps[1:size + 1] = p[:size]
    steps[size + 1:] = p[size:size + n - 1] - p[:n - 1]
    total = np.add.accumulate(steps, axis=0)[size:]
    return np.moveaxis(total / size, 0, axis)


def maximum_filter1d(x, size: int, axis: int = -1, mode: str = "nearest") -> np.ndarray:
    """Centred moving maximum of `size` samples along `axis`."""
    size, lines, axis, p = _windowed(x, size, axis, mode, "maximum_filter1d")
    if p is None:
        return np.moveaxis(lines.copy(), 0, axis)
    out = np.lib.stride_tricks.sliding_window_view(p, size, axis=0).max(axis=-1)
    return np.moveaxis(out, 0, axis)


def gaussian_kernel(sigma: float, truncate: float = 4.0) -> np.ndarray:
    """Normalised Gaussian weights [2r + 1] of standard deviation `sigma` samples, r the radius
    int(truncate sigma + 0.5)."""
    radius = int(truncate * float(sigma) + 0.5)
    k = np.arange(-radius, radius + 1)
    phi = np.exp(-0.5 / (sigma * sigma) * k ** 2)
    return phi / phi.sum()


def gaussian_filter1d(x, sigma: float, axis: int = -1, mode: str = "reflect", truncate: float = 4.0) -> np.ndarray:
    """x smoothed along `axis` by a Gaussian of standard deviation `sigma` samples, cut at
    `truncate` sigma.

    The kernel is symmetric, so each output is the centre sample times the centre weight, then
    for each pair of samples at the same distance (the farthest pair first) their sum times
    their weight."""
    lines, axis = _lines(x, axis)
    w = gaussian_kernel(sigma, truncate)
    r = len(w) // 2
    n = lines.shape[0]
    if n == 0:
        return np.moveaxis(lines.copy(), 0, axis)
    p = _extend(lines, r, r, mode)
    out = p[r:r + n] * w[r]
    for d in range(r, 0, -1):
        out = out + (p[r - d:r - d + n] + p[r + d:r + d + n]) * w[r - d]
    return np.moveaxis(out, 0, axis)


def distance_to_false(mask) -> np.ndarray:
    """[n] float: for each sample of the 1-D boolean `mask`, how many samples away the nearest
    False is (0 on a False). Without any False, sample i is i + 1 away (as if one stood just
    before the start)."""
    mask = np.asarray(mask, dtype=bool)
    if mask.ndim != 1:
        raise ValueError("distance_to_false: a 1-D mask")
    i = np.arange(len(mask))
    zeros = np.flatnonzero(~mask)
    if zeros.size == 0:
        return (i + 1).astype(float)
    k = np.clip(np.searchsorted(zeros, i), 1, len(zeros)) - 1
    nearer = np.minimum(np.abs(i - zeros[k]), np.abs(zeros[np.minimum(k + 1, len(zeros) - 1)] - i))
    return nearer.astype(float)


def median(x) -> np.ndarray:
    """Medians along the last axis of finite x (the mean of the two middle values of an even
    count), as np.median gives them to the last bit: one partition for all the rows, where a
    call of np.median per row costs its overhead per row."""
    x = np.asarray(x, dtype=np.float64)
    w = x.shape[-1]
    part = np.partition(x, [(w - 1) // 2, w // 2], axis=-1)
    if w % 2:
        return part[..., w // 2]
    return (part[..., w // 2 - 1] + part[..., w // 2]) / 2.0
