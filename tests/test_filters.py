"""lsopa_cli.filters against scipy.ndimage, to the last bit: lines long and shorter than the
window, 1-D and 2-D input, every axis; then properties that hold whatever scipy does."""

import numpy as np
import pytest
from scipy import ndimage

from lsopa_cli import filters


def _signals(seed=0):
    rng = np.random.default_rng(seed)
    for n in (1, 2, 3, 5, 8, 13, 40, 257):
        yield rng.normal(size=n) * 10.0 ** rng.integers(-3, 4)
        yield np.cumsum(rng.normal(size=(n, 3)), axis=0)


@pytest.mark.parametrize("size", [1, 2, 3, 4, 7, 12, 25])
def test_moving_average_and_maximum_match_scipy_exactly(size):
    for x in _signals():
        for axis in range(x.ndim):
            np.testing.assert_array_equal(filters.uniform_filter1d(x, size, axis=axis, mode="nearest"),
                                          ndimage.uniform_filter1d(x, size, axis=axis, mode="nearest"))
            np.testing.assert_array_equal(filters.maximum_filter1d(x, size, axis=axis, mode="nearest"),
                                          ndimage.maximum_filter1d(x, size, axis=axis, mode="nearest"))
            np.testing.assert_array_equal(filters.uniform_filter1d(x, size, axis=axis, mode="reflect"),
                                          ndimage.uniform_filter1d(x, size, axis=axis, mode="reflect"))


@pytest.mark.parametrize("sigma", [0.3, 0.6, 1.0, 2.4, 3.7])
def test_gaussian_smoothing_matches_scipy_exactly(sigma):
    for x in _signals(1):
        for axis in range(x.ndim):
            np.testing.assert_array_equal(filters.gaussian_filter1d(x, sigma, axis=axis),
                                          ndimage.gaussian_filter1d(x, sigma, axis=axis))
        np.testing.assert_array_equal(filters.gaussian_filter1d(x, sigma, axis=0, mode="nearest"),
                                      ndimage.gaussian_filter1d(x, sigma, axis=0, mode="nearest"))


def test_distance_to_false_matches_scipy_exactly():
    rng = np.random.default_rng(2)
    masks = [rng.random(n) < p for n in (1, 2, 9, 50, 300) for p in (0.0, 0.3, 0.8, 0.97, 1.0)]
    for m in masks:
        np.testing.assert_array_equal(filters.distance_to_false(m), ndimage.distance_transform_edt(m))


def test_filter_properties():
    """Constants stay constant, a moving average of a ramp is the ramp inside, the maximum
    bounds the signal, the Gaussian weights sum to 1 and are symmetric."""
    c = np.full(30, 2.5)
    np.testing.assert_allclose(filters.uniform_filter1d(c, 5), c, rtol=1e-15)
    np.testing.assert_allclose(filters.gaussian_filter1d(c, 2.0), c, rtol=1e-15)
    ramp = np.arange(20.0)
    np.testing.assert_allclose(filters.uniform_filter1d(ramp, 5)[2:-2], ramp[2:-2], atol=1e-12)
    x = np.sin(np.arange(50) / 3.0)
    assert np.all(filters.maximum_filter1d(x, 4) >= x)
    w = filters.gaussian_kernel(1.7)
    assert len(w) == 2 * int(4 * 1.7 + 0.5) + 1
    np.testing.assert_allclose(w.sum(), 1.0, rtol=1e-15)
    np.testing.assert_array_equal(w, w[::-1])
    np.testing.assert_array_equal(filters.distance_to_false([True, False, True, True, True, False]),
                                  [1.0, 0.0, 1.0, 2.0, 1.0, 0.0])


def test_contact_hysteresis_is_the_frame_by_frame_rule():
    """body._hysteresis (cumulative sums) against the rule run frame by frame: a contact starts
    where low_on & slow_on and lasts while low_off & slow_off."""
    from lsopa_cli.body import _hysteresis

    def frame_by_frame(low_on, low_off, slow_on, slow_off):
        start, keep = low_on & slow_on, low_off & slow_off
        out = np.zeros(start.shape, bool)
        state = start[0]
        for f in range(len(start)):
            state = start[0] if f == 0 else np.where(state, keep[f], start[f])
            out[f] = state
        return out

    rng = np.random.default_rng(3)
    for shape in [(1,), (7,), (400, 4), (150, 2, 3)]:
        for p in (0.2, 0.5, 0.9):
            masks = [rng.random(shape) < p for _ in range(4)]
            np.testing.assert_array_equal(_hysteresis(*masks), frame_by_frame(*masks))
    on = np.array([0, 1, 1, 1, 0, 0, 1, 0], bool)
    off = np.array([0, 1, 1, 1, 1, 0, 1, 1], bool)
    np.testing.assert_array_equal(_hysteresis(on, off, np.ones(8, bool), np.ones(8, bool)),
                                  [0, 1, 1, 1, 1, 0, 1, 1])


def test_medians_match_numpy_exactly():
    rng = np.random.default_rng(4)
    for w in (1, 2, 3, 24, 25):
        x = rng.normal(size=(60, w)) * 10.0 ** rng.integers(-5, 5, size=(60, 1))
        np.testing.assert_array_equal(filters.median(x), np.median(x, axis=-1))
        assert all(filters.median(r) == np.median(r) for r in x)
    assert filters.median([3.0, 1.0, 2.0, 10.0]) == 2.5
