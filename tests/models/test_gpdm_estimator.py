"""The GPDM estimator: fit returns self and sets the learned state, use before fit is an error,
a model rebuilt from stored arrays predicts exactly like the fitted one, and the objective and
the map work with every registered kernel."""

import numpy as np
import pytest

from lsopa_cli import stage_data
from lsopa_cli.artifact_layout import check_groups
from lsopa_cli.errors import InputError
from lsopa_cli.models.gpdm import GPDM, GPDMObjective
from lsopa_cli.models.kernels import DEFAULT_DYNAMICS, DEFAULT_OBSERVATION, KERNELS
from lsopa_cli.models.validation import NotFittedError
from finite_differences import central_fd

NAMES = sorted(KERNELS)
PAIRS = [(d, o) for d in NAMES for o in NAMES]
BOX = (1e-2, 1e2)


def data(n=16, seed=0):
    """Poses that are smooth functions of an angle, NOT centred, and PCA-like latents."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    Y = np.column_stack([np.cos(t), np.sin(t), 0.5 * np.cos(2 * t), 0.3 * np.sin(t) ** 2]) + 3.0
    Y += 0.05 * np.random.default_rng(seed).standard_normal(Y.shape)
    X0 = np.column_stack([np.cos(t), np.sin(t)])
    return Y, X0


def presets(name):
    return np.ones(KERNELS[name].n_params)


def fitted(dyn=DEFAULT_DYNAMICS, obs=DEFAULT_OBSERVATION, max_iter=30):
    Y, X0 = data()
    gp = GPDM(bounds={"alpha": BOX, "beta": BOX, "w": BOX}, max_iter=max_iter,
              dynamics_kernel=dyn, observation_kernel=obs)
    return gp, gp.fit(Y, X0, [0, 8], presets(dyn), presets(obs), np.ones(Y.shape[1])), Y


def test_fit_returns_self_and_sets_the_learned_state():
    gp, out, Y = fitted()
    assert out is gp
    N, D = Y.shape
    assert gp.X_.shape == (N, 2) and gp.alpha_.shape == (4,) and gp.beta_.shape == (2,)
    assert gp.w_.shape == (D,)
    np.testing.assert_allclose(gp.mean_, Y.mean(axis=0), rtol=1e-15)   # centred by the estimator
    assert len(gp.objective_trace_) == gp.n_iter_ + 1 and gp.n_iter_ >= 1
    assert gp.objective_trace_[-1] < gp.objective_trace_[0]
    assert gp.stop_reason_ in {"converged", "ftol", "max_iter"}
    assert gp.objective_ == pytest.approx(gp.objective_trace_[-1], rel=1e-10)
    # the constructor's hyperparameters are kept as given
    assert gp.max_iter == 30 and gp.dynamics_kernel == DEFAULT_DYNAMICS
    # the map reproduces the (uncentred) training poses near the learnt noise level
    assert np.sqrt(np.mean((gp.predict(gp.X_) - Y) ** 2)) < 0.1 * np.std(Y)


def test_max_iter_zero_keeps_the_start():
    Y, X0 = data()
    gp = GPDM(max_iter=0).fit(Y, X0, [0], presets(DEFAULT_DYNAMICS), presets(DEFAULT_OBSERVATION), np.ones(4))
    assert gp.stop_reason_ == "skipped" and gp.n_iter_ == 0 and len(gp.objective_trace_) == 1
    np.testing.assert_array_equal(gp.X_, X0)


def test_use_before_fit_raises_not_fitted():
    gp = GPDM()
    x = np.zeros(2)
    for call in (lambda: gp.predict(x[None]), lambda: gp.predict_var(x[None]), lambda: gp.jacobian(x),
                 lambda: gp.predict_var_grad(x)):
        with pytest.raises(NotFittedError, match="not fitted"):
            call()


def test_fit_rejects_parameters_of_the_wrong_length():
    Y, X0 = data()
    with pytest.raises(ValueError, match="alpha"):
        GPDM(max_iter=1).fit(Y, X0, [0], np.ones(3), np.ones(2), np.ones(4))
    with pytest.raises(ValueError, match="unknown kernel"):
        GPDM(observation_kernel="nope").fit(Y, X0, [0], np.ones(4), np.ones(2), np.ones(4))


@pytest.mark.parametrize("dyn, obs", PAIRS)
def test_rebuilt_from_stored_arrays_predicts_exactly_like_the_fitted_model(dyn, obs):
    gp, _, Y = fitted(dyn, obs, max_iter=10)
    again = GPDM.from_fitted(gp.X_.copy(), gp.alpha_.copy(), gp.beta_.copy(), gp.w_.copy(), Y.copy(),
                             gp.mean_.copy(), dynamics_kernel=dyn, observation_kernel=obs)
    xs = np.random.default_rng(1).standard_normal((5, 2))
    np.testing.assert_array_equal(again.predict(xs), gp.predict(xs))
    np.testing.assert_array_equal(again.predict_var(xs, include_noise=True), gp.predict_var(xs, include_noise=True))
    np.testing.assert_array_equal(again.jacobian(xs[0]), gp.jacobian(xs[0]))
    np.testing.assert_array_equal(again.predict_var_grad(xs[1]), gp.predict_var_grad(xs[1]))


@pytest.mark.parametrize("dyn, obs", PAIRS)
def test_model_group_round_trip_through_stage_data(dyn, obs):
    Y, X0 = data()
    options = {"lam": 1.0, "kappa": 1e3, "bounds": {"alpha": BOX, "beta": BOX, "w": BOX}, "gtol": 1e-3,
               "ftol": 0.0, "fixed_kernels": True, "dynamics_kernel": dyn, "observation_kernel": obs}
    group = stage_data.run_fit(Y, X0, np.array([0, 8]), presets(dyn), presets(obs), np.ones(4), options, 10).to_group()
    # a default model's group holds no kernel names (so it is what it was before kernels could
    # be chosen); another kernel is recorded, so the stages after fit use the same one
    assert group.get("dynamics_kernel") == (None if dyn == DEFAULT_DYNAMICS else dyn)
    assert group.get("observation_kernel") == (None if obs == DEFAULT_OBSERVATION else obs)
    check_groups({"model": group}, "model.h5")
    gp = GPDM(max_iter=10, **options).fit(Y, X0, [0, 8], presets(dyn), presets(obs), np.ones(4))
    xs = np.random.default_rng(2).standard_normal((4, 2))
    f = stage_data.Model.from_group(group).gpdm()
    np.testing.assert_array_equal(f.predict(xs), gp.predict(xs))
    np.testing.assert_array_equal(f.predict_var(xs), gp.predict_var(xs))
    np.testing.assert_array_equal(f.jacobian(xs[0]), gp.jacobian(xs[0]))


def test_layout_rejects_parameters_that_do_not_fit_the_kernel():
    Y, X0 = data()
    options = stage_data.gpdm_options({"fit": {"lambda": 1.0, "kappa": 1e3, "bounds": {"w": BOX}, "gtol": 1e-3,
                                               "kernels": "fixed", "dynamics_kernel": "rbf",
                                               "observation_kernel": DEFAULT_OBSERVATION}}, 4, 2)
    group = stage_data.run_fit(Y, X0, np.array([0, 8]), presets("rbf"), presets(DEFAULT_OBSERVATION),
                               np.ones(4), options, 2).to_group()
    check_groups({"model": group}, "model.h5")
    for edit, why in ((lambda g: g.pop("dynamics_kernel"), "model/alpha has shape [2], expected [4]"),
                      (lambda g: g.update(dynamics_kernel="nope"), "model/dynamics_kernel is 'nope'")):
        bad = dict(group)
        edit(bad)
        with pytest.raises(InputError, match="damaged artifact") as err:
            check_groups({"model": bad}, "model.h5")
        assert why in str(err.value)


@pytest.mark.parametrize("dyn, obs", PAIRS)
def test_objective_gradient_with_every_kernel_pair(dyn, obs):
    rng = np.random.default_rng(3)
    X, Y = rng.standard_normal((9, 2)), rng.standard_normal((9, 3))
    a, b = rng.uniform(0.5, 2, KERNELS[dyn].n_params), rng.uniform(0.5, 2, KERNELS[obs].n_params)
    obj = GPDMObjective(Y - Y.mean(0), [0, 5], lam=1.5, kappa=2.0, dynamics_kernel=dyn, observation_kernel=obs)
    theta = obj.pack(X, a, b, rng.uniform(0.5, 2, 3))
    L, g = obj.log_value_and_grad(theta, 2)
    fd = central_fd(lambda t: obj.log_value_and_grad(t, 2)[0], theta)
    np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())
    assert L == pytest.approx(obj.value(*obj.unpack(theta, 2)), rel=1e-12)


@pytest.mark.parametrize("obs", NAMES)
def test_map_gradients_and_variance_with_every_observation_kernel(obs):
    rng = np.random.default_rng(4)
    X, Y = rng.standard_normal((12, 2)), rng.standard_normal((12, 3))
    gp = GPDM.from_fitted(X, None, rng.uniform(0.5, 2, KERNELS[obs].n_params) * 2, np.ones(3), Y,
                          Y.mean(axis=0), observation_kernel=obs)
    x = np.array([0.3, -0.6])
    fd = np.array([central_fd(lambda v: gp.predict(v)[m], x) for m in range(3)])   # [D, q]
    np.testing.assert_allclose(gp.jacobian(x), fd, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(gp.predict_var_grad(x), central_fd(lambda v: gp.predict_var(v), x),
                               rtol=1e-6, atol=1e-8)
    # the variance is that of the noise-free function: at most the prior variance k(x, x)
    xs = rng.standard_normal((6, 2)) * 3
    var = gp.predict_var(xs)
    assert np.all(var >= 0) and np.all(var <= gp.observation_kernel_.diag(xs, gp.beta_) + 1e-12)
