"""Schedules l(i), theta(i) and the bow direction C."""

import numpy as np
import pytest

from lsopa_cli.transition.schedules import expand_l, expand_theta, resolve_direction


def test_constant_and_list():
    assert np.array_equal(expand_l({"schedule": "constant", "value": 1.5}, 4), np.full(4, 1.5))
    assert np.array_equal(expand_l([0, 1, 2], 3), [0.0, 1.0, 2.0])


def test_sine_zero_bow_at_ends_peak_in_middle():
    n = 15
    l = expand_l({"schedule": "sine", "peak": 2.0}, n)
    i = np.arange(1, n + 1)
    assert np.allclose(l, 2.0 * np.sin(np.pi * i / (n + 1)))
    assert np.argmax(l) == n // 2 and np.isclose(l.max(), 2.0)
    assert np.allclose(l, l[::-1])
    assert l[0] < 0.4 and l[-1] < 0.4


def test_theta_units():
    assert np.allclose(expand_theta({"schedule": "constant", "value": 90}, 2), np.pi / 2)
    assert np.allclose(expand_theta({"schedule": "constant", "value": 1.0, "unit": "rad"}, 2), 1.0)
    assert np.allclose(expand_theta([45, 180, 270], 3), np.deg2rad([45, 180, 270]))
    assert np.allclose(expand_theta([0.5], 1, unit="rad"), 0.5)


@pytest.mark.parametrize("call, match", [
    (lambda: expand_l([1, 2], 3), r"l: the list has 2 values but N' = 3"),
    (lambda: expand_theta([10, 20, 30, 40], 3), r"theta: the list has 4 values but N' = 3"),
    (lambda: expand_l([1, -0.5, 2], 3), r"l: must be >= 0, but l\(2\) = -0.5"),
    (lambda: expand_theta({"schedule": "constant", "value": 0}, 3), r"theta: must be > 0"),
    (lambda: expand_l({"schedule": "cubic", "value": 1}, 3), r"unknown schedule name 'cubic'"),
    (lambda: expand_l({"schedule": "sine"}, 3), r"'sine' needs key\(s\) peak"),
    (lambda: expand_l({"schedule": "sine", "peak": 1, "pek": 2}, 3), r"unknown key\(s\) pek"),
    (lambda: expand_l({"schedule": "constant", "value": "x"}, 3), r"l.value: expected a number"),
    (lambda: expand_l([1, float("nan")], 2), r"l\[1\]: must be finite"),
    (lambda: expand_theta({"schedule": "constant", "value": 1, "unit": "grad"}, 3), r"unit must be"),
    (lambda: expand_l("1 2 3", 3), r"expected a list of 3 numbers"),
    (lambda: expand_l([1], 0), r"N' must be an integer >= 1"),
])
def test_schedule_errors_name_the_problem(call, match):
    with pytest.raises(ValueError, match=match):
        call()


A, B = np.array([0.0, 0.0, 0.0]), np.array([2.0, 0.0, 0.0])


def test_given_C_is_projected_onto_omega():
    c = resolve_direction([5.0, 3.0, 4.0], A, B)
    assert np.allclose(c, [0.0, 0.6, 0.8])


def test_C_parallel_to_d_is_an_error():
    with pytest.raises(ValueError, match="C is parallel to b - a"):
        resolve_direction([-3.0, 0.0, 0.0], A, B)
    with pytest.raises(ValueError, match="length 3"):
        resolve_direction([1.0, 0.0], A, B)


def test_auto_C_follows_the_velocity_mismatch():
    a_prev = np.array([-1.0, -1.0, 0.0])   # v_A = (1, 1, 0): A leaves upward in y
    b_next = np.array([3.0, -1.0, 0.5])    # v_B = (1, -1, 0.5)
    c = resolve_direction("auto", A, B, a_prev=a_prev, b_next=b_next)
    want = np.array([0.0, 2.0, -0.5])      # P (v_A - v_B)
    assert np.allclose(c, want / np.linalg.norm(want))
    assert np.allclose(resolve_direction("auto", A, B, a_prev=a_prev), [0.0, 1.0, 0.0])


def test_auto_C_fallback_is_deterministic_and_in_omega():
    d = np.array([1.0, 2.0, 0.1])
    # No neighbours, and neighbours whose velocities differ only along d: both fall back.
    for kw in ({}, {"a_prev": -d, "b_next": d + 0.5 * d}):
        c = resolve_direction("auto", np.zeros(3), d, **kw)
        assert np.isclose(c @ d, 0.0) and np.isclose(np.linalg.norm(c), 1.0)
        p = np.eye(3)[2] - (d[2] / (d @ d)) * d   # axis z is the most perpendicular to d
        assert np.allclose(c, p / np.linalg.norm(p))


def test_direction_needs_a_plane():
    with pytest.raises(ValueError, match="q = 1"):
        resolve_direction("auto", [0.0], [1.0])
    with pytest.raises(ValueError, match="coincide"):
        resolve_direction([0.0, 1.0], [1.0, 1.0], [1.0, 1.0])
