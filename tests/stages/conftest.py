"""Walk -> swing through every stage, twice: by the pipeline's own steps into real, small
artifacts, and by the stage functions in memory on stage data (no files but the samples). Each
runs a latent method (lsopa) and a pose method (hermite) from the same model. The fits are
capped at a few iterations: these tests are about what the stages pass each other, not the fit."""

from __future__ import annotations

import copy

import pytest
from stage_samples import SAMPLES, small_config

from lsopa_cli import pipeline
from lsopa_cli.artifacts import read_artifact
from lsopa_cli.stages.fit import fit
from lsopa_cli.stages.ingest import ingest
from lsopa_cli.stages.init import init
from lsopa_cli.stages.refit import refit
from lsopa_cli.stages.solve import solve

STAGE_OF = {"a.h5": "ingest", "b.h5": "ingest", "init.h5": "init", "model.h5": "fit",
            "transition.h5": "solve", "refit.h5": "refit"}


@pytest.fixture(scope="session")
def small_runs(tmp_path_factory) -> dict:
    """{"latents": folder, "poses": folder} of the six artifacts of each blend."""
    root = tmp_path_factory.mktemp("stage-data")
    shared = root / "shared"
    shared.mkdir()
    config = small_config()
    pipeline.run_ingest(SAMPLES / "walk.bvh", shared / "a.h5", config)
    pipeline.run_ingest(SAMPLES / "swing.bvh", shared / "b.h5", config)
    pipeline.run_init(shared / "a.h5", shared / "b.h5", shared / "init.h5", config)
    pipeline.run_fit(shared / "init.h5", shared / "model.h5", config, quiet=True)
    out = {}
    for kind, method in (("latents", "lsopa"), ("poses", "hermite")):
        d = root / kind
        d.mkdir()
        for name in ("a.h5", "b.h5", "init.h5", "model.h5"):
            (d / name).write_bytes((shared / name).read_bytes())
        cfg = copy.deepcopy(config)
        cfg["solve"]["method"] = method
        pipeline.run_solve(d / "model.h5", d / "transition.h5", cfg)
        pipeline.run_refit(d / "transition.h5", d / "refit.h5", cfg, quiet=True)
        out[kind] = d
    return out


@pytest.fixture(scope="session")
def artifact(small_runs):
    """artifact(kind, file) -> the read Artifact (kind "latents" or "poses")."""
    def read(kind: str, name: str):
        return read_artifact(small_runs[kind] / name, STAGE_OF[name], "test")
    return read


@pytest.fixture(scope="session")
def chain() -> dict:
    """The stage data of both blends, made in memory: clip_a, clip_b, init, model, and per kind
    ("latents", "poses") its transition and refit."""
    config = small_config()
    clip_a, _ = ingest(str(SAMPLES / "walk.bvh"), config)
    clip_b, _ = ingest(str(SAMPLES / "swing.bvh"), config)
    data = init(clip_a, clip_b, config)
    model = fit(data, config)
    out = {"clip_a": clip_a, "clip_b": clip_b, "init": data, "model": model}
    for kind, method in (("latents", "lsopa"), ("poses", "hermite")):
        trans = solve(clip_a, clip_b, data, model, small_config(method))
        out[kind] = {"transition": trans, "refit": refit(model, trans, config)}
    return out
