"""Shared fixtures: the real CMU data folder and a temp-file maker."""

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
