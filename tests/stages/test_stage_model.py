"""The model group as a Model, and the fit stage that makes one from InitData."""

import numpy as np
import pytest
from stage_samples import assert_same_group, small_config

from lsopa_cli.errors import InputError
from lsopa_cli.models.gpdm import GPDM
from lsopa_cli.stage_data import Model
from lsopa_cli.stages.fit import fit


def test_a_stored_model_group_round_trips(artifact):
    group = artifact("latents", "model.h5")["model"]
    model = Model.from_group(group, "x.h5")
    assert model.dynamics_kernel is None and model.kernels() == {"dynamics_kernel": "rbf_linear",
                                                                 "observation_kernel": "rbf"}
    assert isinstance(model.n_iter, int) and isinstance(model.stop_reason, str) and model.lam == 1.0
    assert_same_group(model.to_group(), group)


def test_a_model_rebuilds_its_estimator(artifact):
    model = Model.from_group(artifact("latents", "model.h5")["model"])
    gp = model.gpdm()
    assert isinstance(gp, GPDM)
    # the map reproduces its training poses closely (the GP smooths them a little)
    assert np.abs(gp.predict(model.X) - model.Y).mean() < 0.1 * np.abs(model.Y - model.mean).mean()


def test_a_damaged_model_group_is_named(artifact):
    group = artifact("latents", "model.h5")["model"]
    with pytest.raises(InputError, match=r"^x\.h5: damaged artifact: no model/alpha$"):
        Model.from_group({k: v for k, v in group.items() if k != "alpha"}, "x.h5")
    with pytest.raises(InputError, match=r"model/alpha has shape \[2\], expected \[4\]"):
        Model.from_group({**group, "alpha": group["alpha"][:2]})
    with pytest.raises(InputError, match="model/X holds NaN"):
        Model.from_group({**group, "X": np.full_like(group["X"], np.nan)})


def test_fit_on_init_data(chain):
    data = chain["init"]
    model = fit(data, small_config())
    assert model.X.shape == data.X0.shape and model.w.shape == (data.Y.shape[1],)
    np.testing.assert_array_equal(model.Y, data.Y)
    np.testing.assert_array_equal(model.starts, data.starts)
    assert 0 < model.n_iter <= 15 and len(model.objective_trace) == model.n_iter + 1
    assert model.objective < model.objective_trace[0]
    assert model.to_group().keys() == chain["model"].to_group().keys()


def test_a_sparse_fit_records_its_inducing_count_and_the_refit_follows(chain):
    """fit.approximation sparse: the model says how many inducing latents it was fitted on (an
    exact fit's group names none), the group round-trips, and the refit on [A; T; B] is sparse
    on as many. auto with N = 40 frames (<= 120) stays exact."""
    from lsopa_cli.artifact_layout import check_group
    from lsopa_cli.stages.refit import refit

    data = chain["init"]
    config = small_config()
    config["fit"].update(approximation="sparse", inducing=8)
    model = fit(data, config)
    assert model.inducing == 8 and "inducing" not in chain["model"].to_group()
    group = model.to_group()
    check_group("model", group)
    assert Model.from_group(group).inducing == 8
    # a different fit from the exact one (same start, same cap)
    assert not np.array_equal(model.X, chain["model"].X)
    again = refit(model, chain["latents"]["transition"], config)
    assert again.model.inducing == 8
    check_group("refit", again.to_group())
    config["fit"]["approximation"] = "auto"
    exact = fit(data, config)
    assert exact.inducing is None
    np.testing.assert_array_equal(exact.X, chain["model"].X)
