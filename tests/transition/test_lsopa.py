"""LSOPA transition latents: constraints (19)-(21), the two solvers, degenerate cases, baselines."""

from functools import cache

import numpy as np
import pytest

from lsopa_cli.transition.baselines import linear_path, random_path
from lsopa_cli.transition.lsopa import constraint_residuals, solve_lsopa
from lsopa_cli.transition.schedules import expand_l, expand_theta

N = 15


def tanh_decoder(seed, q=3, D=30):
    """A smooth synthetic decoder y = tanh(A x + b0) [D] and its Jacobian [D, q]."""
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((D, q))
    b0 = rng.standard_normal(D)

    def decode(x):
        return np.tanh(A @ x + b0)

    def jac(x):
        return (1.0 - np.tanh(A @ x + b0) ** 2)[:, None] * A

    return decode, jac


def problem(seed, q=3):
    """A random, seeded transition problem: a, b, decoder, l [N], theta [N] (rad), C [q]."""
    rng = np.random.default_rng(1000 + seed)
    a = rng.standard_normal(q)
    b = a + rng.uniform(0.8, 2.0) * rng.standard_normal(q)
    l = expand_l({"schedule": "sine", "peak": rng.uniform(1.0, 4.0)}, N)
    theta = expand_theta({"schedule": "constant", "value": rng.uniform(30.0, 120.0)}, N)
    decode, jac = tanh_decoder(seed, q)
    return a, b, decode, jac, l, theta, rng.standard_normal(q)


@cache
def solved(seed, solver, q=3):
    a, b, decode, jac, l, theta, C = problem(seed, q)
    return solve_lsopa(a, b, decode, l, theta, C, decode_jacobian=jac, solver=solver)


def frame_objective(decode, x, x_prev):
    return np.linalg.norm(decode(x) - decode(x_prev))


@pytest.mark.parametrize("solver", ["trust-constr", "angle"])
@pytest.mark.parametrize("seed", range(4))
def test_constraints_hold_at_the_solution(seed, solver):
    a, b, _, _, l, theta, _ = problem(seed)
    res = solved(seed, solver)
    assert res.latents.shape == (N, 3) and res.success.all(), res.status
    assert res.max_raw_residual <= 1e-6 and res.max_residual <= 1e-6
    for mine, theirs in zip(constraint_residuals(res.latents, a, b, l, theta, res.direction),
                            (res.residual_19, res.residual_20, res.residual_21)):
        assert np.allclose(mine, theirs, atol=1e-12)
    assert np.all(res.iterations < 100)


@pytest.mark.parametrize("seed", range(6))
def test_trust_constr_and_angle_parametrisation_agree(seed):
    tc, ang = solved(seed, "trust-constr"), solved(seed, "angle")
    assert np.allclose(tc.latents, ang.latents, atol=1e-4, rtol=0)
    assert np.allclose(tc.objective, ang.objective, atol=1e-6, rtol=1e-6)


def test_trust_constr_is_local_the_angle_search_global():
    # Seed 15 (1 of the first 40): frame 1's objective on its arc has a minimum on the cone's
    # edge and a slightly worse one inside; the interior point method leaves the edge's basin
    # and returns the inner one, a feasible local minimum. The grid search finds the edge.
    tc, ang = solved(15, "trust-constr"), solved(15, "angle")
    assert tc.max_raw_residual <= 1e-6 and tc.success.all()
    assert ang.objective[0] < tc.objective[0] - 1e-5


@pytest.mark.parametrize("solver", ["trust-constr", "angle"])
@pytest.mark.parametrize("seed", [0, 1])
def test_no_worse_than_a_dense_sampling_of_the_feasible_set(seed, solver):
    a, b, decode, _, l, theta, _ = problem(seed)
    res = solved(seed, solver)
    c = res.direction
    e = (b - a) / np.linalg.norm(b - a)
    w = np.cross(e, c)                      # completes (c, w), a basis of omega for q = 3
    prev = np.vstack([a, res.latents])
    for i in range(N):
        t, r = (i + 1) / (N + 1), l[i] * np.linalg.norm(b - a) / (N + 1)
        phi = np.linspace(-theta[i], theta[i], 4001)
        pts = a + t * (b - a) + r * (np.cos(phi)[:, None] * c + np.sin(phi)[:, None] * w)
        brute = min(frame_objective(decode, p, prev[i]) for p in pts)
        # 1e-7 relative: the interior point stops ~1e-8 rad inside an active cone boundary.
        assert res.objective[i] <= brute * (1 + 1e-7) + 1e-12


def test_start_at_C_is_feasible_and_never_better_than_sampled_start():
    a, b, decode, jac, l, theta, C = problem(0)
    res = solve_lsopa(a, b, decode, l, theta, C, decode_jacobian=jac, start="C")
    assert res.max_raw_residual <= 1e-6
    # Frame 1 starts from the same x'_0 = a for both, so its objective is comparable.
    assert res.objective[0] >= solved(0, "trust-constr").objective[0] - 1e-9


@pytest.mark.parametrize("theta_deg, gap", [(0.5, 1.0), (200.0, 1e-6)])
def test_narrow_cones_and_tiny_gaps_still_converge(theta_deg, gap):
    a, b, decode, jac, l, _, C = problem(1)
    b = a + gap * (b - a)
    theta = np.full(N, np.deg2rad(theta_deg))
    tc = solve_lsopa(a, b, decode, l, theta, C, decode_jacobian=jac)
    ang = solve_lsopa(a, b, decode, l, theta, C, decode_jacobian=jac, solver="angle")
    assert tc.success.all(), tc.status
    assert tc.max_raw_residual <= 1e-6 * gap and ang.max_residual <= 1e-6 * gap
    assert np.allclose(tc.latents, ang.latents, atol=1e-4 * gap, rtol=0)


def test_finite_difference_jacobian_gives_the_same_latents():
    a, b, decode, _, l, theta, C = problem(2)
    res = solve_lsopa(a, b, decode, l, theta, C)
    assert res.max_raw_residual <= 1e-6
    assert np.allclose(res.latents, solved(2, "trust-constr").latents, atol=1e-6)


@pytest.mark.parametrize("q", [2, 4])
def test_other_latent_dimensions_agree(q):
    a, b, decode, jac, l, theta, C = problem(3, q)
    tc, ang = solved(3, "trust-constr", q), solved(3, "angle", q)
    assert tc.max_raw_residual <= 1e-6 and ang.max_residual <= 1e-6
    assert np.allclose(tc.latents, ang.latents, atol=1e-4)


@pytest.mark.parametrize("solver", ["trust-constr", "angle"])
def test_zero_bow_is_exactly_the_linear_path(solver):
    a, b, decode, jac, _, theta, C = problem(0)
    res = solve_lsopa(a, b, decode, np.zeros(N), theta, C, decode_jacobian=jac, solver=solver)
    assert np.array_equal(res.latents, linear_path(a, b, N))
    assert res.status == ["linear: l = 0"] * N and res.max_residual == 0.0
    # Zero only on some frames: those frames are LI's latents, the others bow.
    l = expand_l({"schedule": "sine", "peak": 2.0}, N)
    l[[0, 7, 14]] = 0.0
    res = solve_lsopa(a, b, decode, l, theta, C, decode_jacobian=jac, solver=solver)
    lin = linear_path(a, b, N)
    assert np.array_equal(res.latents[[0, 7, 14]], lin[[0, 7, 14]])
    assert not np.allclose(res.latents[1], lin[1]) and res.max_residual <= 1e-6


def test_theta_180_or_more_allows_any_direction():
    a, b, decode, jac, l, _, C = problem(1)
    wide = np.full(N, np.deg2rad(200.0))
    tc = solve_lsopa(a, b, decode, l, wide, C, decode_jacobian=jac)
    ang = solve_lsopa(a, b, decode, l, wide, C, decode_jacobian=jac, solver="angle")
    assert np.allclose(tc.latents, ang.latents, atol=1e-4)
    assert np.all(tc.residual_21 == 0.0) and tc.max_raw_residual <= 1e-6
    assert any("theta >= 180" in note for note in tc.notes)
    # Frame 1 (same x'_0 = a) is the global minimum over the whole circle...
    c = tc.direction
    e = (b - a) / np.linalg.norm(b - a)
    w = np.cross(e, c)
    phi = np.linspace(-np.pi, np.pi, 7201)
    r = l[0] * np.linalg.norm(b - a) / (N + 1)
    pts = a + (b - a) / (N + 1) + r * (np.cos(phi)[:, None] * c + np.sin(phi)[:, None] * w)
    assert tc.objective[0] <= min(frame_objective(decode, p, a) for p in pts) + 1e-9
    # ... and no worse than with a narrow cone, which it need not respect.
    narrow = solve_lsopa(a, b, decode, l, np.full(N, np.deg2rad(10.0)), C, decode_jacobian=jac,
                         solver="angle")
    assert tc.objective[0] <= narrow.objective[0] + 1e-12


def test_q1_is_the_linear_path():
    decode, jac = tanh_decoder(0, q=1)
    res = solve_lsopa([0.5], [2.0], decode, np.ones(N), np.full(N, 1.0), "auto",
                      decode_jacobian=jac)
    assert np.array_equal(res.latents, linear_path([0.5], [2.0], N))
    assert res.direction is None and "q = 1" in res.notes[0]


@pytest.mark.parametrize("gap", [0.0, 1e-13])
def test_a_equals_b_gives_a_straight_path_and_ignores_C(gap):
    decode, jac = tanh_decoder(0)
    a = np.array([0.3, -0.2, 1.0])
    b = a + gap * np.array([1.0, 0.0, 0.0])
    res = solve_lsopa(a, b, decode, np.full(N, 3.0), np.full(N, 0.5), np.zeros(3))
    assert np.array_equal(res.latents, linear_path(a, b, N))
    assert np.allclose(res.latents, a, atol=1e-12)
    assert res.status[0] == "degenerate: |d| ~ 0" and "coincide" in res.notes[0]


def test_C_parallel_to_d_is_a_configuration_error():
    a, b, decode, jac, l, theta, _ = problem(0)
    with pytest.raises(ValueError, match="C is parallel to b - a"):
        solve_lsopa(a, b, decode, l, theta, 2.5 * (b - a), decode_jacobian=jac)


def test_auto_C_is_resolved_and_used():
    a, b, decode, jac, l, theta, _ = problem(0)
    res = solve_lsopa(a, b, decode, l, theta, "auto", decode_jacobian=jac, a_prev=a - 0.1,
                      b_next=b + np.array([0.1, -0.1, 0.0]))
    assert np.isclose(res.direction @ (b - a), 0.0) and res.max_residual <= 1e-6


def test_residual_21_is_positive_outside_the_cone():
    a, b = np.zeros(3), np.array([1.0, 0.0, 0.0])
    c = np.array([0.0, 1.0, 0.0])
    l, theta = np.array([2.0]), np.array([np.deg2rad(30.0)])
    r = l[0] * 1.0 / 2
    inside = np.array([[0.5, r * np.cos(0.4), r * np.sin(0.4)]])     # 23 deg off c
    outside = np.array([[0.5, 0.0, r]])                             # 90 deg off c
    r19, r20, r21 = constraint_residuals(inside, a, b, l, theta, c)
    assert r19[0] < 1e-15 and r20[0] < 1e-15 and r21[0] == 0.0
    r19, r20, r21 = constraint_residuals(outside, a, b, l, theta, c)
    assert np.isclose(r21[0], np.deg2rad(60.0)) and r19[0] < 1e-15 and r20[0] < 1e-15
    _, r20, _ = constraint_residuals(np.array([[0.5, 0.0, 2 * r]]), a, b, l, theta, c)
    assert np.isclose(r20[0], r)


def test_bad_arguments():
    a, b, decode, jac, l, theta, C = problem(0)
    with pytest.raises(ValueError, match="solver"):
        solve_lsopa(a, b, decode, l, theta, C, solver="slsqp")
    with pytest.raises(ValueError, match="l and theta"):
        solve_lsopa(a, b, decode, l, theta[:-1], C)


def test_linear_path():
    x = linear_path([0.0, 1.0], [4.0, 1.0], 3)
    assert np.allclose(x, [[1.0, 1.0], [2.0, 1.0], [3.0, 1.0]])


def test_random_path_is_seeded_in_the_box_and_moves_forward():
    a, b = np.array([0.0, 1.0, -1.0]), np.array([2.0, -1.0, 3.0])
    x = random_path(a, b, 20, seed=7)
    assert x.shape == (20, 3)
    assert np.array_equal(x, random_path(a, b, 20, seed=7))
    assert not np.allclose(x, random_path(a, b, 20, seed=8))
    assert np.all(x >= np.minimum(a, b)) and np.all(x <= np.maximum(a, b))
    assert np.all(np.diff((x - a) @ (b - a)) >= 0)
