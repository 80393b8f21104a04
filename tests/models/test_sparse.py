"""The sparse (inducing-latent) GPDM objective: gradients vs finite differences, the exact
objective when every latent is an inducing one, the inducing rule, and the fit with it."""

import numpy as np
import pytest
from test_gpdm import assert_grad_close, central_fd, circle_data, problem

from lsopa_cli.models.gpdm import GPDM, GPDMObjective
from lsopa_cli.models.kernels import KERNELS
from lsopa_cli.models.sparse import SPARSE, SparseGPDMObjective, inducing_count, inducing_rows

N, Q = 20, 3


@pytest.mark.parametrize("starts,lam,m", [([0], 1.0, 6), ([0, 12], 23.0, 6), ([0, 12], 1.0, 9)])
def test_gradient_log_params(starts, lam, m):
    X, a, b, w, Y = problem(seed=1, n=N)
    obj = SparseGPDMObjective(Y, starts, m, lam=lam)
    theta = obj.pack(X, a, b, w)
    _, g = obj.log_value_and_grad(theta, Q)
    fd = central_fd(lambda t: obj.log_value_and_grad(t, Q)[0], theta)
    assert_grad_close(g, fd, "all")


@pytest.mark.parametrize("obs,dyn", [("rbf_linear", "rbf"), ("rbf", "rbf")])
def test_gradient_other_kernels(obs, dyn):
    """Each registered kernel's cross-kernel gradients, in both roles."""
    X, _, _, w, Y = problem(seed=3, n=N)
    rng = np.random.default_rng(5)
    a = np.array(KERNELS[dyn].presets) * rng.uniform(0.7, 1.4, KERNELS[dyn].n_params)
    b = np.array(KERNELS[obs].presets) * rng.uniform(0.7, 1.4, KERNELS[obs].n_params)
    obj = SparseGPDMObjective(Y, [0, 9], 7, lam=2.0, dynamics_kernel=dyn, observation_kernel=obs)
    theta = obj.pack(X, a, b, w)
    _, g = obj.log_value_and_grad(theta, Q)
    fd = central_fd(lambda t: obj.log_value_and_grad(t, Q)[0], theta)
    assert_grad_close(g, fd, "all")


@pytest.mark.parametrize("starts", [[0], [0, 12]])
def test_every_latent_inducing_is_the_exact_objective(starts):
    """Z = X: the Nystrom approximation K_nm K_mm^-1 K_mn is K itself, so L is the exact L (up to
    the jitter on K_mm), values and gradients; the exact objective is checked against a naive
    loop implementation in test_gpdm."""
    X, a, b, w, Y = problem(seed=2, n=N)
    sparse = SparseGPDMObjective(Y, starts, N, lam=3.0)
    exact = GPDMObjective(Y, starts, lam=3.0)
    assert len(sparse.rows) == N
    for u, v in zip(sparse.value_and_grad(X, a, b, w), exact.value_and_grad(X, a, b, w)):
        np.testing.assert_allclose(u, v, rtol=1e-4, atol=1e-4 * np.max(np.abs(v)))


def test_fewer_inducing_latents_change_the_objective():
    X, a, b, w, Y = problem(seed=2, n=N)
    exact = GPDMObjective(Y, [0, 12]).value(X, a, b, w)
    assert abs(SparseGPDMObjective(Y, [0, 12], 6).value(X, a, b, w) - exact) > 1.0


def test_inducing_rows_rule():
    rows = inducing_rows(600, [0, 300], 48)
    assert len(rows) == 48 and np.all(np.diff(rows) > 0)
    # shared in proportion, each sequence's first and last frame included, evenly spaced
    assert {0, 299, 300, 599} <= set(rows.tolist())
    assert (rows < 300).sum() == 24
    steps = np.diff(rows[rows < 300])
    assert steps.max() - steps.min() <= 1
    # as many as there are frames or more: all of them
    np.testing.assert_array_equal(inducing_rows(30, [0, 10], 40), np.arange(30))


def test_inducing_rows_short_sequence_keeps_its_ends():
    rows = inducing_rows(100, [0, 95], 10)
    assert {0, 94, 95, 99} <= set(rows.tolist())
    assert (rows >= 95).sum() == SPARSE.min_per_sequence


def test_inducing_count_rule():
    assert inducing_count("exact", 48, 600) is None
    assert inducing_count("sparse", 48, 600) == 48
    assert inducing_count("sparse", 48, 48) is None          # all of them: the exact fit
    assert inducing_count("auto", 48, SPARSE.auto_frames) is None
    assert inducing_count("auto", 48, SPARSE.auto_frames + 1) == 48
    with pytest.raises(ValueError):
        inducing_count("fitc", 48, 600)


def test_sparse_fit_decreases_both_objectives_and_keeps_the_exact_map():
    Y, mean = circle_data(n=60)
    X0 = np.column_stack([Y[:, :2], np.zeros(60)])
    w0 = np.ones(Y.shape[1])
    A0, B0 = [0.9, 1.0, 0.1, np.e], [1.0, np.e]
    gp = GPDM(max_iter=200, fixed_kernels=True, center=False, inducing=12).fit(Y, X0, [0, 30], A0, B0, w0)
    trace = gp.objective_trace_
    assert trace[-1] < trace[0] and gp.objective_ == pytest.approx(trace[-1], rel=1e-9)
    sparse = SparseGPDMObjective(Y, [0, 30], 12)
    assert gp.objective_ == pytest.approx(sparse.value(gp.X_, gp.alpha_, gp.beta_, gp.w_), rel=1e-12)
    exact = GPDMObjective(Y, [0, 30])
    assert exact.value(gp.X_, gp.alpha_, gp.beta_, gp.w_) < exact.value(X0, A0, B0, w0)
    # the map conditions on all 60 latents exactly, as an exact fit's does
    ref = GPDM.from_fitted(gp.X_, gp.alpha_, gp.beta_, gp.w_, Y, np.zeros(Y.shape[1]))
    np.testing.assert_array_equal(gp.predict(gp.X_[::7]), ref.predict(gp.X_[::7]))


def test_sparse_fit_is_deterministic():
    Y, _ = circle_data(n=40)
    X0 = np.column_stack([Y[:, :2], np.zeros(40)])
    args = (Y, X0, [0, 20], [0.9, 1.0, 0.1, np.e], [1.0, np.e], np.ones(Y.shape[1]))
    a = GPDM(max_iter=30, fixed_kernels=True, inducing=8).fit(*args)
    b = GPDM(max_iter=30, fixed_kernels=True, inducing=8).fit(*args)
    np.testing.assert_array_equal(a.X_, b.X_)
    np.testing.assert_array_equal(a.w_, b.w_)
