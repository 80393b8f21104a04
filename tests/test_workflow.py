"""The Snakemake workflow (workflow/Snakefile) on the samples: the same BVHs as `lsopa blend`,
nothing to do on a rerun, only the stages after an edited config section rerun, a killed run
finishes without redoing what it had done, and the transition table matches the artifacts."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from lsopa_cli.cli import main

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = shutil.which("snakemake", path=str(Path(sys.executable).parent)) or shutil.which("snakemake")
pytestmark = pytest.mark.skipif(SNAKEMAKE is None, reason="snakemake not installed (pip install '.[workflow]')")
LSOPA = str(Path(sys.executable).parent / "lsopa")


def _run(tmp_path, *extra, config=None, pairs=None, check=True, dry=False):
    args = [SNAKEMAKE, "-s", str(ROOT / "workflow" / "Snakefile"), "--cores", "2", "--directory", str(ROOT),
            "--config", f"pairs={pairs or ROOT / 'data_samples' / 'pairs.txt'}", f"build={tmp_path}/build",
            f"out={tmp_path}/out", f"lsopa={LSOPA}"] + ([f"config={config}"] if config else []) + list(extra)
    if dry:
        args.append("-n")
    r = subprocess.run(args, capture_output=True, text=True)
    if check:
        assert r.returncode == 0, r.stderr[-3000:]
    return r


def _jobs(dry_run_output: str) -> dict:
    """{rule: count} from a dry run's job stats table."""
    lines = dry_run_output.split("Job stats:")[1].splitlines()[3:]
    out = {}
    for line in lines:
        fields = line.split()
        if len(fields) != 2 or fields[0] == "total":
            break
        out[fields[0]] = int(fields[1])
    return out


# The shared run's config: a latent method (so the table has its fit and variance columns) with
# the fits capped, since the workflow's plumbing is under test. The default method goes through
# the workflow in the killed-run test, and through its rules' commands in tests/test_one_chain.py.
SOLVE = "solve:\n  method: lsopa\n"


@pytest.fixture(scope="module")
def workdir(tmp_path_factory, capped_config):
    """A finished run of every sample pair (its config: workdir / "config.yaml")."""
    d = tmp_path_factory.mktemp("wf")
    config = d / "config.yaml"
    config.write_text(capped_config(SOLVE).read_text())
    _run(d, config=config)
    return d


def test_the_workflow_blends_every_pair_like_blend_and_a_rerun_has_nothing_to_do(workdir, tmp_path):
    from lsopa_cli.batch import clip_keys, read_pairs

    pairs = read_pairs(str(ROOT / "data_samples" / "pairs.txt"))
    key = clip_keys(sorted({c for p in pairs for c in p}))
    config = workdir / "config.yaml"
    for a, b in pairs:
        ref = tmp_path / "ref.bvh"
        # blend in this process: the same code as the command (tests/test_one_chain.py), no start-up
        done = CliRunner().invoke(main, ["blend", str(ROOT / a), str(ROOT / b), "-o", str(ref), "--quiet",
                                         "--config", str(config)])
        assert done.exit_code == 0, done.output
        assert (workdir / "out" / f"{key[a]}--{key[b]}.bvh").read_bytes() == ref.read_bytes()
    r = _run(workdir, config=config, dry=True)
    assert "Nothing to be done" in r.stdout + r.stderr


def test_the_table_matches_the_artifacts(workdir):
    from lsopa_cli.artifacts import read_artifact
    from lsopa_cli.batch import read_pairs

    n_pairs = len(read_pairs(str(ROOT / "data_samples" / "pairs.txt")))
    rows = json.loads((workdir / "out" / "transitions.json").read_text())["rows"]
    assert len(rows) == n_pairs and (workdir / "out" / "transitions.csv").read_text().count("\n") == n_pairs + 1
    for row in rows:
        name = Path(row["bvh"]).stem
        d = workdir / "build" / "pairs" / name
        model = read_artifact(d / "model.h5", "fit", "test")["model"]
        trans = read_artifact(d / "transition.h5", "solve", "test")["transition"]
        assert row["method"] == "lsopa" and row["frames"] == 15
        assert row["fit_stop_reason"] == model["stop_reason"]
        assert row["max_variance"] == pytest.approx(float(trans["variance"].max()), abs=1e-4)
        assert row["t_fit_s"] == pytest.approx(float((d / "model.h5.time").read_text()), abs=1e-3)
        assert row["skate_ratio"] == pytest.approx(row["skate_cm"] / max(row["clips_skate_cm"], 1e-9), rel=1e-2)


def _times(folder: Path) -> dict:
    """{file name: its .time file's mtime} of every pair's artifacts and BVH under `folder`."""
    return {p.relative_to(folder): p.stat().st_mtime_ns for p in folder.rglob("*.time") if "clips" not in p.parts}


def test_editing_only_solve_reruns_only_solve_refit_and_export(workdir, tmp_path):
    """An edit to solve reruns every part, and in each pair only solve, refit and export; then a
    deleted BVH reruns its part alone. (It changes the shared run, so it comes after the other
    tests that read it.)"""
    text = (workdir / "config.yaml").read_text()
    assert SOLVE in text
    edited = tmp_path / "c.yaml"
    edited.write_text(text.replace(SOLVE, SOLVE + "  frames: 16\n"))
    n_pairs = len((workdir / "out" / "transitions.csv").read_text().splitlines()) - 1
    assert n_pairs == 3
    parts = 2                                     # the 3 sample pairs at two a part
    assert _jobs(_run(workdir, config=edited, dry=True).stdout) == {"part": parts, "table": 1, "all": 1}
    before = _times(workdir)
    _run(workdir, config=edited)
    after = _times(workdir)
    assert after.keys() == before.keys()
    assert {p.name.split(".")[0] if p.parts[0] == "build" else "bvh" for p in after if after[p] != before[p]} == \
        {"transition", "refit", "bvh"}
    assert sum(after[p] != before[p] for p in after) == 3 * n_pairs
    gone = next((workdir / "out").glob("*.bvh"))
    gone.unlink()
    assert _jobs(_run(workdir, config=edited, dry=True).stdout) == {"part": 1, "table": 1, "all": 1}


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["ctrl-c", "lost-node"])
def test_a_killed_run_finishes_without_redoing_completed_pairs(tmp_path, sig):
    """Four pairs in two parts, the default config: the whole run (Snakemake and its job) stopped
    once a BVH is written, by Ctrl-C or as a lost node is (SIGKILL; then --unlock, as the
    Snakefile's header says); --rerun-incomplete finishes it without redoing the pairs done.

    Not SIGTERM to Snakemake: its handler takes the scheduler's lock and can hang when the signal
    lands while the scheduler holds it (seen once in CI). How `lsopa part` itself stops on SIGTERM
    is tested in tests/test_batch.py."""
    pairs = tmp_path / "pairs.txt"
    pairs.write_text("".join(f"data_samples/{a} data_samples/{b}\n" for a, b in (
        ("walk.bvh", "swing.bvh"), ("swing.bvh", "walk.bvh"), ("walk.amc", "swing.bvh"), ("swing.bvh", "walk.amc"))))
    args = [SNAKEMAKE, "-s", str(ROOT / "workflow" / "Snakefile"), "--cores", "1", "--directory", str(ROOT),
            "--config", f"pairs={pairs}", f"build={tmp_path}/build",
            f"out={tmp_path}/out", f"lsopa={LSOPA}"]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    out = tmp_path / "out"
    deadline = time.time() + 120
    while not list(out.glob("*.bvh")) and time.time() < deadline:
        time.sleep(0.2)
    os.killpg(proc.pid, sig)
    proc.wait(timeout=60)
    done = {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in out.glob("*.bvh")}
    assert done and len(done) < 4
    if sig == signal.SIGKILL:
        assert "cannot be locked" in _run(tmp_path, pairs=pairs, check=False).stderr
        _run(tmp_path, "--unlock", pairs=pairs)
    _run(tmp_path, "--rerun-incomplete", pairs=pairs)
    for name, (mtime, data) in done.items():
        assert (out / name).stat().st_mtime_ns == mtime and (out / name).read_bytes() == data
    assert len(list(out.glob("*.bvh"))) == 4 and (out / "transitions.csv").is_file()


def test_pairs_of_a_folder(tmp_path):
    from click.testing import CliRunner

    from lsopa_cli.cli import main

    lib = tmp_path / "lib"
    lib.mkdir()
    for name in ("walk.bvh", "swing.bvh", "walk.amc", "walk.asf"):
        shutil.copy(ROOT / "data_samples" / name, lib / name)
    (lib / "lost.amc").write_text("x")                    # no lost.asf: left out, with a warning
    out = tmp_path / "pairs.txt"
    r = CliRunner().invoke(main, ["pairs", str(lib), "--all", "-o", str(out)])
    assert r.exit_code == 0, r.output
    lines = [l.split() for l in out.read_text().splitlines() if not l.startswith("#")]
    # the three clips share one skeleton: all 6 ordered pairs, none of a clip with itself
    assert len(lines) == 6 and all(a != b for a, b in lines) and "lost.amc" in r.output
    r = CliRunner().invoke(main, ["pairs", str(lib), "--from", str(lib / "walk.bvh"), "--to", str(lib),
                                  "-o", str(out)])
    assert r.exit_code == 0 and len([l for l in out.read_text().splitlines() if not l.startswith("#")]) == 2
    r = CliRunner().invoke(main, ["pairs", str(lib), "-o", str(out)])
    assert r.exit_code == 2 and "give one of" in r.output


def test_pairs_within_a_cmu_subject_keep_to_one_skeleton(cmu, tmp_path):
    from click.testing import CliRunner

    from lsopa_cli.cli import main

    out = tmp_path / "pairs.txt"
    r = CliRunner().invoke(main, ["pairs", str(cmu), "--within", "2", "-o", str(out)])
    assert r.exit_code == 0, r.output
    lines = [l.split() for l in out.read_text().splitlines() if not l.startswith("#")]
    assert len(lines) == 6 * 5 and all("/02/02_0" in a and "/02/02_0" in b for a, b in lines)
    # 11_01.amc (the ASF skeleton) and 11_01.bvh (DAZ) cannot be blended: no pair at all
    r = CliRunner().invoke(main, ["pairs", str(cmu), "--within", "11", "-o", str(tmp_path / "p11.txt")])
    assert r.exit_code == 2 and "same skeleton" in r.output
