"""The project's habits that code can check: one version, recorded by every artifact and named by
the changelog; the BLAS pin done by the command, not by importing the package."""

import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import h5py
from click.testing import CliRunner

import lsopa_cli
from lsopa_cli.cli import main

REPO = Path(__file__).resolve().parents[1]
WALK = REPO / "data_samples" / "walk.bvh"


def test_the_artifact_records_the_package_version(tmp_path):
    out = tmp_path / "a.h5"
    done = CliRunner().invoke(main, ["ingest", str(WALK), "-o", str(out)])
    assert done.exit_code == 0, done.output
    with h5py.File(out, "r") as fh:
        recorded = fh.attrs["tool_version"]
    assert (recorded.decode() if isinstance(recorded, bytes) else recorded) == lsopa_cli.__version__
    assert re.fullmatch(r"\d+\.\d+\.\d+", lsopa_cli.__version__)
    done = CliRunner().invoke(main, ["--version"])
    assert lsopa_cli.__version__ in done.output


def test_one_version_and_the_changelog_names_it():
    spec = tomllib.loads((REPO / "pyproject.toml").read_text())
    assert "version" in spec["project"]["dynamic"] and "version" not in spec["project"]
    assert spec["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "lsopa_cli.__version__"}
    released = re.findall(r"^## (\d+\.\d+\.\d+)\b", (REPO / "CHANGELOG.md").read_text(), flags=re.M)
    assert released and released[0] == lsopa_cli.__version__, \
        "the newest release in CHANGELOG.md must be lsopa_cli.__version__: bump both when outputs change"


def _blas_variables_after(code: str) -> str:
    env = {k: v for k, v in os.environ.items()
           if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "LSOPA_BLAS_THREADS")}
    done = subprocess.run([sys.executable, "-c", code + "; import os; print(os.environ.get('OPENBLAS_NUM_THREADS'))"],
                          env=env, capture_output=True, text=True, cwd=REPO, check=True)
    return done.stdout.strip().splitlines()[-1]


def test_blas_pin_is_the_commands_not_the_packages():
    assert _blas_variables_after("import lsopa_cli.models.gpdm") == "None"
    assert _blas_variables_after("import lsopa_cli.cli") == "1"
    # and the command pins before numpy loads, or the pin would not take effect
    assert _blas_variables_after("import sys, lsopa_cli.blas as b; assert 'numpy' not in sys.modules") == "None"
