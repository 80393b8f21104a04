"""One chain: `blend` (in memory; through --keep-artifacts it runs the stage commands' own
steps, tests/test_cli.py), the commands `make batch` runs,
the workflow's rule commands, `evaluate`'s pairs suite and `plot` make the same frames for the
same inputs and config, a latent method's and a pose method's. The reference is the stage
commands' own BVH; evaluate and plot are compared by joint positions (they take the frames
without writing them, the BVH holds them to 6 decimals)."""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from lsopa_cli.batch import make_rules
from lsopa_cli.cli import main
from lsopa_cli.formats.bvh import read_bvh
from lsopa_cli.skeleton import global_transforms
from lsopa_cli.stage_table import STAGES

ROOT = Path(__file__).resolve().parents[1]
A, B = "data_samples/walk.bvh", "data_samples/swing.bvh"
METHODS = ("linear", "continuation")      # a latent method (fits the model) and a pose method (skips it)
SMALL = "init:\n  context_a: 20\n  context_b: 20\nfit:\n  max_iter: 15\nrefit:\n  max_iter: 15\nsolve:\n  frames: 5\n"


def _cli(*args) -> str:
    r = CliRunner().invoke(main, [str(a) for a in args])
    assert r.exit_code == 0, r.output
    return r.output


def _config(tmp_path, method) -> Path:
    path = tmp_path / f"{method}.yaml"
    path.write_text(SMALL.replace("solve:\n", f"solve:\n  method: {method}\n"))
    return path


def _run_commands(commands) -> None:
    """Run `lsopa ...` command lines in this process, each output's folder made first (as the
    engines make them)."""
    for line in commands:
        argv = shlex.split(line)
        Path(argv[argv.index("-o") + 1]).parent.mkdir(parents=True, exist_ok=True)
        if "--dir" in argv:
            Path(argv[argv.index("--dir") + 1]).mkdir(parents=True, exist_ok=True)
        _cli(*argv[1:])


def _make_commands(tmp_path, config) -> list[str]:
    """The lsopa commands `make batch` runs for the pair, as `make -n` prints them from the rules
    `lsopa batch-rules` writes (pattern rules: make fills in every name): its clips' ingests and
    its part's `lsopa part`."""
    pairs = tmp_path / "pairs.txt"
    pairs.write_text(f"{A} {B}\n")
    rules = make_rules(str(pairs), str(config), build=str(tmp_path / "mk"), out=str(tmp_path / "mk-out"))
    (tmp_path / "rules.mk").write_text(rules)
    target = str(tmp_path / "mk" / "parts" / "0.done")
    dry = subprocess.run(["make", "-n", "-f", str(tmp_path / "rules.mk"), target], capture_output=True, text=True)
    assert dry.returncode == 0, dry.stderr
    return [line for line in dry.stdout.splitlines()
            if line.startswith("lsopa ") and line.split()[1] not in ("config", "table")]


def _snakemake_commands(tmp_path, config) -> list[str] | None:
    """The shell commands of the workflow's rules for the pair (a dry run prints them)."""
    snakemake = shutil.which("snakemake", path=str(Path(sys.executable).parent)) or shutil.which("snakemake")
    if snakemake is None:
        return None
    pairs = tmp_path / "pairs.txt"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r = subprocess.run([snakemake, "-s", str(ROOT / "workflow" / "Snakefile"), "-n", "-p", "--cores", "1",
                        "--directory", str(ROOT), "--config", f"pairs={pairs}", f"build={tmp_path}/sm",
                        f"out={tmp_path}/sm-out", "lsopa=lsopa", f"config={config}"],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr[-2000:]
    # A dry run prints each job's "Shell command: ..."; a group's jobs in name order, so they are
    # put in the stages' order here.
    commands = [line.split("Shell command:", 1)[1].strip() for line in (r.stdout + r.stderr).splitlines()
                if "Shell command: lsopa " in line and " table " not in line]
    order = [s.name for s in STAGES] + ["part"]
    return sorted(commands, key=lambda c: order.index(c.split()[1]))


def _positions(motion) -> np.ndarray:
    return global_transforms(motion.skeleton, motion.rotations, motion.root_positions)[1]


@pytest.mark.parametrize("method", METHODS)
def test_every_entry_point_runs_one_chain(tmp_path, monkeypatch, method):
    monkeypatch.chdir(ROOT)
    config = _config(tmp_path, method)
    d = tmp_path / "stages"
    d.mkdir()
    # The reference: the stage commands by hand, file to file.
    _cli("ingest", A, "-o", d / "a.h5", "--config", config)
    _cli("ingest", B, "-o", d / "b.h5", "--config", config)
    _cli("init", d / "a.h5", d / "b.h5", "-o", d / "init.h5", "--config", config)
    _cli("fit", d / "init.h5", "-o", d / "model.h5", "--config", config, "--quiet")
    _cli("solve", d / "model.h5", "-o", d / "transition.h5", "--config", config)
    _cli("refit", d / "transition.h5", "-o", d / "refit.h5", "--config", config, "--quiet")
    _cli("export", d / "refit.h5", "-o", d / "out.bvh", "--config", config)
    reference = (d / "out.bvh").read_bytes()

    _cli("blend", A, B, "-o", tmp_path / "blend.bvh", "--config", config, "--quiet")
    assert (tmp_path / "blend.bvh").read_bytes() == reference      # in memory, no artifacts

    _run_commands(_make_commands(tmp_path, config))
    assert (tmp_path / "mk-out" / "walk_bvh--swing_bvh.bvh").read_bytes() == reference
    commands = _snakemake_commands(tmp_path, config)
    if commands is not None:
        assert [c.split()[1] for c in commands] == ["ingest", "ingest", "part"]
        _run_commands(commands)
        assert (tmp_path / "sm-out" / "walk_bvh--swing_bvh.bvh").read_bytes() == reference

    written = read_bvh(str(d / "out.bvh"))
    t0, t1 = read_bvh(A).n_frames, written.n_frames - read_bvh(B).n_frames
    expected = _positions(written)

    # evaluate's pairs suite measures the frames it made: the ones blend writes.
    from lsopa_cli.config import load_config
    from lsopa_cli.evaluation import pairs as pairs_suite

    seen = []
    monkeypatch.setattr(pairs_suite, "measure_motion",
                        lambda motion, s0, s1, w: seen.append((motion, s0, s1)) or {"skate_cm": 0.0})
    monkeypatch.setattr(pairs_suite, "checks", lambda figures, n: {})
    monkeypatch.setattr(pairs_suite, "summarise_pairs", lambda rows, methods: {})
    monkeypatch.setattr(pairs_suite, "pairs_markdown", lambda summary, methods: "")
    suite = {"pairs": [pairs_suite.Pair("p", str(ROOT / A), str(ROOT / B), (5,))], "methods": (method,),
             "window": 2.0}
    pairs_suite.run_pairs(suite, load_config(config), tmp_path / "eval")
    (motion, s0, s1), = seen
    assert (s0, s1) == (t0, t1)
    np.testing.assert_allclose(_positions(motion), expected, atol=1e-3)

    # plot draws A's last frame, the transition and B's first frame as blend writes them.
    from lsopa_cli.evaluation import compare
    from lsopa_cli.pipeline import ClipInput

    drawn = []
    monkeypatch.setattr(compare, "filmstrip_figure", lambda rows, *args: drawn.extend(rows))
    monkeypatch.setattr(compare, "latent_figure", lambda *args: None)
    compare.compare_blend(ClipInput(A), ClipInput(B), load_config(config), tmp_path / "plot", methods=(method,))
    (name, positions), = drawn
    unit = written.skeleton.unit_cm
    np.testing.assert_allclose(positions, expected[t0 - 1: t1 + 1] * unit, atol=1e-3 * unit)
