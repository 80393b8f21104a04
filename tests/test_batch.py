"""`make batch`: pairs through stage artifacts as make targets, in parallel, incremental."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from lsopa_cli.batch import make_rules, read_pairs
from lsopa_cli.errors import InputError

REPO = Path(__file__).resolve().parents[1]


def lsopa_here(folder: Path) -> Path:
    """An `lsopa` command that runs this checkout's package (an installed entry point may run
    another copy)."""
    path = folder / "lsopa"
    path.write_text(f"#!/bin/sh\nPYTHONPATH={REPO}${{PYTHONPATH:+:$PYTHONPATH}} exec {sys.executable} -m lsopa_cli \"$@\"\n")
    path.chmod(0o755)
    return path


def _make(tmp_path, config, *extra):
    LSOPA = tmp_path / "lsopa"
    cmd = ["make", "--no-print-directory", "-C", str(REPO), "-j2", "batch", f"BUILD={tmp_path}/build",
           f"OUT={tmp_path}/out", f"CONFIG={config}", f"LSOPA={LSOPA}", "PAIRS=data_samples/pairs.txt",
           # The venv stamp is the set-up's business, not this test's.
           "VENV_STAMP=", *extra]
    done = subprocess.run(cmd, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    return [line.split()[1] for line in done.stdout.splitlines() if line.startswith(str(LSOPA))]


def _stamps(tmp_path) -> dict:
    """{stage file: (its bytes, its .time file's mtime)} of every pair's artifacts and BVH: a
    stage that ran rewrote its .time file."""
    files = [p for p in (tmp_path / "build" / "pairs").rglob("*.h5")] + list((tmp_path / "out").rglob("*.bvh"))
    return {p.relative_to(tmp_path): (p.read_bytes(), Path(f"{p}.time").stat().st_mtime_ns) for p in files}


@pytest.mark.skipif(shutil.which("make") is None, reason="needs make")
def test_batch_runs_in_parallel_then_has_nothing_to_do(tmp_path, capped_config):
    lsopa_here(tmp_path)
    config = tmp_path / "config.yaml"
    capped = capped_config().read_text()     # the fits capped: make's plumbing is under test
    config.write_text("solve:\n  method: linear\n" + capped)
    first = _make(tmp_path, config)
    pairs = read_pairs(REPO / "data_samples" / "pairs.txt")
    assert first.count("chain") == len(pairs)              # a pair's stages in one call
    assert first.count("ingest") == 3                      # each clip ingested once
    assert first.count("table") == 1                       # and the transition table at the end
    outputs = sorted((tmp_path / "out" / "batch").glob("*.bvh"))
    assert len(outputs) == len(pairs)
    assert (tmp_path / "out" / "batch" / "transitions.csv").read_text().count("\n") == len(pairs) + 1
    assert _make(tmp_path, config) == []                     # second run: nothing to do
    # An edit to the solve section reruns solve and what follows it, nothing before.
    before = _stamps(tmp_path)
    config.write_text("solve:\n  method: linear\n  frames: 10\n" + capped)
    third = _make(tmp_path, config)
    assert sorted(set(third)) == ["chain", "table"] and third.count("chain") == len(pairs)
    after = _stamps(tmp_path)
    ran = {p.name for p in after if after[p][1] != before[p][1]}
    kept = {p.name for p in after if after[p] == before[p]}
    assert ran == {"transition.h5", "refit.h5"} | {p.name for p in outputs}
    assert kept == {"init.h5", "model.h5"}
    assert _make(tmp_path, config) == []                     # and then nothing again


def test_pairs_file_errors(tmp_path):
    bad = tmp_path / "pairs.txt"
    bad.write_text("# comment\na.bvh b.bvh\nonly_one.bvh\n")
    with pytest.raises(InputError, match=r"pairs.txt:3: expected two clip paths"):
        read_pairs(bad)
    bad.write_text("# nothing\n")
    with pytest.raises(InputError, match="no pairs"):
        make_rules(str(bad), "c.yaml")


def test_same_file_names_in_different_folders_do_not_collide(tmp_path):
    pairs = tmp_path / "pairs.txt"
    pairs.write_text("x/walk.bvh y/walk.bvh\ny/walk.bvh x/walk.bvh\n")
    rules = make_rules(str(pairs), "c.yaml", stamps=False)
    keys = [line.split(":=")[0] for line in rules.splitlines() if line.startswith("CLIP_")]
    assert len(keys) == 2 and len(set(keys)) == 2
    pairs.write_text("a.bvh b.bvh\na.bvh b.bvh\n")
    with pytest.raises(InputError, match="pairs.txt:2: .*twice"):
        read_pairs(pairs)
