"""`make batch`: pairs through stage artifacts as make targets, in parallel, incremental."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from lsopa_cli.batch import make_rules, read_pairs
from lsopa_cli.errors import InputError

REPO = Path(__file__).resolve().parents[1]
LSOPA = Path(sys.executable).with_name("lsopa")


def _make(tmp_path, config, *extra):
    cmd = ["make", "--no-print-directory", "-C", str(REPO), "-j2", "batch", f"BUILD={tmp_path}/build",
           f"OUT={tmp_path}/out", f"CONFIG={config}", f"LSOPA={LSOPA}", "PAIRS=data_samples/pairs.txt",
           # The venv stamp is the set-up's business, not this test's.
           "VENV_STAMP=", *extra]
    done = subprocess.run(cmd, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    return [line.split()[1] for line in done.stdout.splitlines() if line.startswith(str(LSOPA))]


@pytest.mark.skipif(shutil.which("make") is None or not LSOPA.exists(), reason="needs make and the installed lsopa")
def test_batch_runs_in_parallel_then_has_nothing_to_do(tmp_path):
    config = tmp_path / "config.yaml"
    config.write_text("fit:\n  max_iter: 60\nrefit:\n  max_iter: 20\n")
    first = _make(tmp_path, config)
    pairs = read_pairs(REPO / "data_samples" / "pairs.txt")
    assert first.count("export") == len(pairs)
    assert first.count("ingest") == 3                      # each clip ingested once
    assert first.count("table") == 1                       # and the transition table at the end
    outputs = sorted((tmp_path / "out" / "batch").glob("*.bvh"))
    assert len(outputs) == len(pairs)
    assert (tmp_path / "out" / "batch" / "transitions.csv").read_text().count("\n") == len(pairs) + 1
    assert _make(tmp_path, config) == []                     # second run: nothing to do
    # An edit to the solve section reruns solve and what follows it, nothing before.
    config.write_text("fit:\n  max_iter: 60\nrefit:\n  max_iter: 20\nsolve:\n  frames: 10\n")
    third = _make(tmp_path, config)
    assert sorted(set(third)) == ["export", "refit", "solve", "table"]
    assert third.count("solve") == len(pairs)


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
