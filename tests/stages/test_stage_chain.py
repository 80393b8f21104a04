"""Each stage function's output, as its group, is exactly what the pipeline wrote; and the
stages chained in memory agree with the pipeline's artifacts."""

import numpy as np
import pytest
from stage_samples import SAMPLES, assert_same_group, small_config

from lsopa_cli.stage_data import from_artifact
from lsopa_cli.stages.export import export
from lsopa_cli.stages.fit import fit
from lsopa_cli.stages.ingest import ingest
from lsopa_cli.stages.init import init
from lsopa_cli.stages.refit import refit
from lsopa_cli.stages.solve import solve

METHOD = {"latents": "lsopa", "poses": "hermite"}
EXPORTED = ("clip_a", "clip_b", "init", "transition", "refit")


@pytest.mark.parametrize("kind", ["latents", "poses"])
def test_each_stage_returns_the_group_the_pipeline_wrote(artifact, kind):
    config = small_config(METHOD[kind])
    assert_same_group(ingest(str(SAMPLES / "walk.bvh"), config)[0].to_group(), artifact(kind, "a.h5")["clip"])
    clips = from_artifact(artifact(kind, "a.h5"), "clip") + from_artifact(artifact(kind, "b.h5"), "clip")
    assert_same_group(init(*clips, config).to_group(), artifact(kind, "init.h5")["init"])
    model = fit(*from_artifact(artifact(kind, "init.h5"), "init"), config)
    assert_same_group(model.to_group(), artifact(kind, "model.h5")["model"])
    solved = solve(*from_artifact(artifact(kind, "model.h5"), "clip_a", "clip_b", "init", "model"), config)
    assert_same_group(solved.to_group(), artifact(kind, "transition.h5")["transition"])
    refitted = refit(*from_artifact(artifact(kind, "transition.h5"), "model", "transition"), config)
    assert_same_group(refitted.to_group(), artifact(kind, "refit.h5")["refit"])


@pytest.mark.parametrize("kind", ["latents", "poses"])
def test_the_stages_chained_in_memory_agree_with_the_artifacts(artifact, chain, kind):
    # Not to the bit: arrays fresh from the maths and arrays read back from HDF5 lie differently
    # in memory, and BLAS may then round differently (1e-15 here).
    stored = artifact(kind, "refit.h5")
    made = {"clip_a": chain["clip_a"], "clip_b": chain["clip_b"], "init": chain["init"],
            "model": chain["model"], **chain[kind]}
    assert set(made) == set(stored.groups)
    for name, data in made.items():
        assert_same_group(data.to_group(), stored[name], name, rtol=1e-9)
    mine, theirs = export(*(made[n] for n in EXPORTED))[1], export(*from_artifact(stored, *EXPORTED))[1]
    np.testing.assert_allclose(mine, theirs, rtol=1e-9, atol=1e-9)
