"""Start-up: the commands that do no numerics (`--version`, `--help`, `config`) load none of the
stages, methods or heavy libraries, so they start in about the time of numpy alone. Each check
runs in a fresh interpreter (this process has imported everything already) and reads its
sys.modules; bench/bench_speed.py measures the times."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# What a start-up must not load: the optimisers, interpolators and HDF5 the stages use, the
# stage modules, the runner, the transition methods and the GPDM.
HEAVY = ("scipy.optimize", "scipy.interpolate", "scipy.ndimage", "scipy.spatial", "h5py",
         "lsopa_cli.pipeline", "lsopa_cli.stages", "lsopa_cli.transition.methods", "lsopa_cli.models.gpdm")

_PROBE = """
import json, sys
from click.testing import CliRunner
from lsopa_cli.cli import main
args = json.loads(sys.argv[1])
if args is not None:
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
print(json.dumps(sorted(sys.modules)))
"""


def _loaded(args) -> set[str]:
    """The modules a fresh interpreter holds after importing lsopa_cli.cli and running `args`
    (None: only the import)."""
    r = subprocess.run([sys.executable, "-c", _PROBE, json.dumps(args)], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return set(json.loads(r.stdout.splitlines()[-1]))


@pytest.mark.parametrize("args", [None, ["--version"], ["--help"], ["config"], ["config", "--stage", "export"]],
                         ids=["import", "version", "help", "config", "config-stage"])
def test_start_up_loads_no_stage_method_or_heavy_library(args):
    loaded = _loaded(args)
    assert "lsopa_cli.cli" in loaded
    heavy = sorted(m for m in loaded if any(m == h or m.startswith(h + ".") for h in HEAVY))
    assert not heavy, f"lsopa {' '.join(args or ['(import)'])} loaded {len(heavy)} of them: {heavy[:6]} ..."


def test_a_stage_loads_its_module_when_it_runs():
    """The stage table holds the stage functions without importing them up front: reading the
    table loads no stage module, taking a Stage's function loads its module (and gives the
    function of the stage's name there)."""
    probe = ("import sys\nfrom lsopa_cli.stage_table import BY_NAME\n"
             "assert 'lsopa_cli.stages.export' not in sys.modules\n"
             "f = BY_NAME['export'].function\n"
             "assert f.__module__ == 'lsopa_cli.stages.export' and 'lsopa_cli.stages.export' in sys.modules\n")
    r = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_a_default_blend_loads_no_scipy_or_h5py(tmp_path):
    """The default method's blend (a pose method: no fit, stages in memory) needs numpy alone:
    its rotations and filters are lsopa_cli.rotation and lsopa_cli.filters, and no artifact is
    written. scipy (its array-API layer, sparse, special, the optimisers) and h5py would each
    add a tenth of a second or more to every blend's start."""
    loaded = _loaded(["blend", "data_samples/walk.bvh", "data_samples/swing.bvh", "-o", str(tmp_path / "out.bvh"),
                      "--quiet"])
    assert "lsopa_cli.pipeline" in loaded and "lsopa_cli.finishing" in loaded
    heavy = sorted(m for m in loaded if m.split(".")[0] in ("scipy", "h5py"))
    assert not heavy, f"a default blend loaded {len(heavy)} of them: {heavy[:6]} ..."
