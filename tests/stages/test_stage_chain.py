"""Each stage function's output, as its group, is exactly what the pipeline wrote; and the
runner's in-memory chain (pipeline.Chain) hands each stage exactly what the file steps read
back, so both give the same frames to the bit."""

import numpy as np
import pytest
from stage_samples import SAMPLES, assert_same_group, small_config

from lsopa_cli.pipeline import Chain, ClipInput, run_stage
from lsopa_cli.stage_data import from_artifact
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
def test_the_chain_in_memory_makes_the_artifacts_groups_and_frames_to_the_bit(artifact, kind):
    stored = artifact(kind, "refit.h5")
    made = Chain(ClipInput(SAMPLES / "walk.bvh"), ClipInput(SAMPLES / "swing.bvh")).run(small_config(METHOD[kind]))
    for name in stored.groups:
        if kind == "poses" and name == "model":
            # The stored pose run reused the latent run's model; the chain fits none for a pose method.
            assert made["model"].skipped and "hermite" in made["model"].reason
            continue
        assert_same_group(made[name].to_group(), stored[name], name)
    theirs = run_stage("export", *from_artifact(stored, *EXPORTED), config=small_config(METHOD[kind]))
    np.testing.assert_array_equal(made["frames"].channel_values(), theirs.channel_values())
