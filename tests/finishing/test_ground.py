"""The root's height follows the legs in a transition (finishing.ground)."""

import numpy as np
import pytest

from lsopa_cli.finishing.ground import ground_root
from lsopa_cli.finishing.params import DEFAULT

from lsopa_cli.skeleton import global_transforms

from synthetic import FPS, pose as _pose, root_height as _root_height, skeleton as _skeleton

RAMP_S = DEFAULT.root_ramp_s


def _lowest_foot(sk, rot, root):
    pos = global_transforms(sk, rot, root)[1]
    ends = pos[:, [3, 7], 1]                                    # ankles; toes sit 6 cm lower
    toes = pos[:, [4, 8], 1]
    return np.minimum(ends.min(axis=1), toes.min(axis=1))


def test_a_floating_transition_is_stood_on_the_ground():
    sk = _skeleton()
    n_a, n_t, n_b = 120, 240, 120
    n = n_a + n_t + n_b
    rot = _pose(n, np.zeros(n))
    root = np.zeros((n, 3))
    root[:, 1] = _root_height(sk)
    root[:, 0] = np.linspace(0, 50, n)
    lift = np.zeros(n)
    lift[n_a: n_a + n_t] = 10.0 * np.sin(np.linspace(0, np.pi, n_t)) ** 0.25   # floats up to 10 cm
    floating = root.copy()
    floating[:, 1] += lift
    out = ground_root(sk, rot, floating, FPS, n_a, n_a + n_t)
    # A and B untouched, the planar path untouched
    np.testing.assert_array_equal(out[:n_a], floating[:n_a])
    np.testing.assert_array_equal(out[n_a + n_t:], floating[n_a + n_t:])
    np.testing.assert_array_equal(out[:, [0, 2]], floating[:, [0, 2]])
    low = _lowest_foot(sk, rot, out)
    ramp = int(RAMP_S * FPS)
    inner = slice(n_a + ramp + 12, n_a + n_t - ramp - 12)
    # the clips stand with the toes 1 cm up: so does the transition, away from the seam ramps
    assert np.abs(low[inner] - 1.0).max() < 0.05
    # and no jump at the seams: the root's vertical step stays below its floating step
    steps = np.abs(np.diff(out[:, 1]))
    assert steps.max() <= np.abs(np.diff(floating[:, 1])).max() + 0.2


def test_level_blends_from_a_to_b_and_legless_spans_are_unchanged():
    sk = _skeleton()
    n = 300
    rot = _pose(n, np.zeros(n))
    root = np.zeros((n, 3))
    root[:, 1] = _root_height(sk)
    root[200:, 1] -= 4.0                  # B stands 4 cm lower; the transition floats at A's height
    out = ground_root(sk, rot, root, FPS, 100, 200)
    low = _lowest_foot(sk, rot, out)
    mid = 150
    assert low[mid] == pytest.approx(1.0 - 4.0 * (mid - 99) / 101, abs=0.1)
    # Only down: a transition whose feet dip under the level is not raised (the foot lock lifts
    # the feet instead of pulling planted ones out of reach).
    dipping = root.copy()
    dipping[100:200, 1] -= 3.0
    np.testing.assert_array_equal(ground_root(sk, rot, dipping, FPS, 100, 200)[100:200, 1] <= dipping[100:200, 1], True)
    # A span with no frames of A is left alone
    np.testing.assert_array_equal(ground_root(sk, rot, root, FPS, 0, 200), root)
