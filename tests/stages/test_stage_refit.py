"""The refit group as a Refit (refitted, or skipped for a pose method), and the refit stage."""

import pytest
from stage_samples import assert_same_group, small_config

from lsopa_cli.errors import InputError
from lsopa_cli.stage_data import Model, Refit
from lsopa_cli.stages.refit import refit


@pytest.mark.parametrize("kind", ["latents", "poses"])
def test_a_stored_refit_group_round_trips(artifact, kind):
    group = artifact(kind, "refit.h5")["refit"]
    data = Refit.from_group(group, "x.h5")
    assert data.skipped == (kind == "poses")
    if data.skipped:
        assert data.reason == "method hermite makes poses, not latents"
    else:
        assert isinstance(data.model, Model) and (data.n_a, data.n_transition) == (20, 5)
        assert data.model.X.shape[0] == 45
    assert_same_group(data.to_group(), group)


def test_a_damaged_refit_group_is_named(artifact):
    group = artifact("latents", "refit.h5")["refit"]
    with pytest.raises(InputError, match=r"^x\.h5: damaged artifact: no refit/n_a$"):
        Refit.from_group({k: v for k, v in group.items() if k != "n_a"}, "x.h5")
    with pytest.raises(InputError, match=r"refit/Y has shape \[.*\], expected \[M,D\] with M = 45"):
        Refit.from_group({**group, "Y": group["Y"][:-1]})


def test_refit_of_a_latent_and_a_pose_transition(chain):
    config = small_config()
    model, trans = chain["model"], chain["latents"]["transition"]
    data = refit(model, trans, config)
    assert not data.skipped and (data.n_a, data.n_transition) == (20, 5)
    assert data.model.X.shape == (45, model.X.shape[1]) and list(data.model.starts) == [0]
    # the refit sequence is A's window, the transition, then B's window
    assert (data.model.Y[20:25] == trans.features).all() and (data.model.Y[25:] == model.Y[20:]).all()
    skipped = refit(model, chain["poses"]["transition"], config)
    assert skipped.skipped and skipped.model is None
    assert skipped.to_group() == {"skipped": 1, "reason": "method hermite makes poses, not latents"}
