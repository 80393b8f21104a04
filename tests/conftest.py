"""Shared fixtures: the real CMU data folder, a temp-file maker, and the capped-fit config and
blend of the tests about plumbing (commands, artifacts, engines, files), not about the fit."""

from __future__ import annotations

# Before any test module imports numpy: BLAS on one thread, as the `lsopa` command runs it, so
# the tests see the command's bytes (lsopa_cli/blas.py).
from lsopa_cli.blas import pin_threads

pin_threads()

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
# The commands the tests start (lsopa, make, snakemake) import this checkout's lsopa_cli, not
# whichever one the environment installed in editable mode.
os.environ["PYTHONPATH"] = os.pathsep.join([str(REPO)] + [p for p in [os.environ.get("PYTHONPATH")] if p])
CMU_DIR = REPO.parent / "shared" / "data" / "cmu"   # ../shared/data/cmu relative to the repo root


@pytest.fixture(scope="session")
def cmu() -> Path:
    """Path of the real CMU takes; tests that need them skip cleanly in a fresh clone."""
    if not (CMU_DIR / "README.md").is_file():
        pytest.skip(f"CMU data not found at {CMU_DIR}")
    return CMU_DIR


@pytest.fixture
def make_file(tmp_path):
    """make_file(name, content, crlf=False) -> Path of a new file in a temp dir (str or bytes)."""
    def make(name: str, content: str | bytes, crlf: bool = False) -> Path:
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, str):
            if crlf:
                content = content.replace("\r\n", "\n").replace("\n", "\r\n")
            content = content.encode("utf-8")
        path.write_bytes(content)
        return path
    return make


# The fits of the plumbing tests: a few iterations each. What those tests check (files, layouts,
# checksums, reruns, tables, errors) is the same for any fit; the full fit's quality is the
# regression suite's and the model tests' business.
CAPPED_FIT = "fit:\n  max_iter: 15\nrefit:\n  max_iter: 15\n"
SAMPLES = REPO / "data_samples"


@pytest.fixture(scope="session")
def capped_config(tmp_path_factory):
    """capped_config(text="") -> a config file of `text` (YAML sections other than fit and refit)
    with the fits capped (CAPPED_FIT); every other key is the default."""
    folder = tmp_path_factory.mktemp("capped-config")
    made = []

    def make(text: str = "") -> Path:
        assert "fit:" not in text, "the capped config sets fit and refit itself"
        path = folder / f"capped-{len(made)}.yaml"
        path.write_text(text + CAPPED_FIT)
        made.append(path)
        return path
    return make


@pytest.fixture(scope="session")
def capped_blend(tmp_path_factory, capped_config):
    """The folder of one latent-method blend of the samples (walk -> swing, --method linear, the
    fits capped), read-only: o.bvh and every stage artifact (a.h5, b.h5, init.h5, model.h5,
    transition.h5, refit.h5). Tests that damage an artifact copy it first."""
    from click.testing import CliRunner

    from lsopa_cli.cli import main

    d = tmp_path_factory.mktemp("capped-blend")
    r = CliRunner().invoke(main, ["blend", str(SAMPLES / "walk.bvh"), str(SAMPLES / "swing.bvh"), "-o",
                                  str(d / "o.bvh"), "--method", "linear", "--keep-artifacts", str(d), "--quiet",
                                  "--config", str(capped_config())])
    assert r.exit_code == 0, r.output
    return d
