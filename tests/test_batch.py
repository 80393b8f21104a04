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
    # The 3 sample pairs in 2 parts (two pairs a part, a batch this small), each part one call.
    assert len(pairs) == 3 and first.count("part") == 2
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
    assert sorted(set(third)) == ["part", "table"] and third.count("part") == 2
    after = _stamps(tmp_path)
    ran = {p.name for p in after if after[p][1] != before[p][1]}
    kept = {p.name for p in after if after[p] == before[p]}
    assert ran == {"transition.h5", "refit.h5"} | {p.name for p in outputs}
    assert kept == {"init.h5", "model.h5"}
    assert _make(tmp_path, config) == []                     # and then nothing again
    # A deleted output is made again, and only it: its part runs, its pair's stages and the
    # part's other pair are kept.
    gone = outputs[0]
    before, data = _stamps(tmp_path), gone.read_bytes()
    gone.unlink()
    assert sorted(_make(tmp_path, config)) == ["part", "table"]
    after = _stamps(tmp_path)
    assert gone.read_bytes() == data
    assert {p.name for p in after if after[p][1] != before[p][1]} == {gone.name}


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


def _library_pairs(tmp_path, n_clips: int) -> Path:
    """A pairs file of every ordered pair of `n_clips` small distinct files (planning reads
    their bytes, nothing parses them)."""
    lib = tmp_path / "lib"
    lib.mkdir(exist_ok=True)
    for i in range(n_clips):
        (lib / f"c{i:03d}.bvh").write_text(f"clip {i}\n")
    clips = [f"{lib}/c{i:03d}.bvh" for i in range(n_clips)]
    pairs = tmp_path / f"pairs-{n_clips}.txt"
    pairs.write_text("# all pairs\n" + "".join(f"{a} {b}\n" for a in clips for b in clips if a != b))
    return pairs


def test_the_rules_grow_with_the_parts_not_the_pairs(tmp_path):
    """22,350 pairs plan as at most MAX_PARTS part targets: the rules of 150 clips' 22,350 pairs
    and of a tenth of those pairs are as long (the same clips, MAX_PARTS parts each), and the
    part files hold every pair once, in order, with its name."""
    from lsopa_cli.batch import MAX_PARTS, clip_keys, pair_name, read_part

    pairs = _library_pairs(tmp_path, 150)
    every = read_pairs(pairs)
    assert len(every) == 150 * 149 > 20 * MAX_PARTS
    few = tmp_path / "few.txt"
    few.write_text("".join(f"{a} {b}\n" for a, b in every[::10]))
    assert len(read_pairs(few)) > MAX_PARTS and {c for p in read_pairs(few) for c in p} == {c for p in every for c in p}
    build = tmp_path / "build"
    rules = make_rules(str(pairs), "c.yaml", build=str(build), out=str(tmp_path / "out"))
    parts = [line for line in rules.splitlines() if line.startswith(f" {build}/parts/")]
    assert len(parts) == MAX_PARTS
    assert len(rules.splitlines()) == len(make_rules(str(few), "c.yaml", stamps=False).splitlines())
    key = clip_keys(sorted({c for p in every for c in p}))
    written = [t for n in range(MAX_PARTS) for t in read_part(build / "parts" / f"{n}.pairs")]
    assert written == [(a, b, pair_name(key[a], key[b])) for a, b in every]
    assert not (build / "parts" / f"{MAX_PARTS}.pairs").exists()


def test_a_clip_changes_exactly_the_part_files_that_hold_it(tmp_path):
    from lsopa_cli.batch import plan

    pairs = _library_pairs(tmp_path, 40)          # 1,560 pairs: 780 parts of 2
    build = tmp_path / "build"
    plan(str(pairs), str(build), str(tmp_path / "out"))
    files = sorted((build / "parts").glob("*.pairs"))
    before = {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in files}
    plan(str(pairs), str(build), str(tmp_path / "out"))
    assert {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in files} == before      # nothing rewritten
    (tmp_path / "lib" / "c007.bvh").write_text("another clip\n")
    plan(str(pairs), str(build), str(tmp_path / "out"))
    changed = {p for p in files if p.read_bytes() != before[p][0]}
    holding = {p for p in files if "/c007.bvh " in p.read_text()}
    assert changed == holding and 0 < len(holding) < len(files)


@pytest.mark.parametrize("line", ["a.bvh b.bvh ../../etc--x", "a.bvh b.bvh x--y/z", "a.bvh b.bvh", "`id`.bvh b.bvh a--b"])
def test_a_part_file_names_only_pairs(tmp_path, line):
    from lsopa_cli.batch import read_part

    part = tmp_path / "0.pairs"
    part.write_text(f"inputs 00\n{line}\n")
    with pytest.raises(InputError, match="0.pairs:2:"):
        read_part(part)


def _cli(*args) -> str:
    from click.testing import CliRunner

    from lsopa_cli.cli import main

    done = CliRunner().invoke(main, [str(a) for a in args])
    assert done.exit_code == 0, done.output
    return done.output


def _planned_part(tmp_path, config, monkeypatch, n_pairs: int):
    """The sample pairs' first `n_pairs` planned as one part (MIN_PART_PAIRS = n_pairs), their
    clips ingested: (pairs, clip keys, build, out, the `lsopa part` arguments)."""
    from lsopa_cli import batch

    monkeypatch.chdir(REPO)
    monkeypatch.setattr(batch, "MIN_PART_PAIRS", n_pairs)
    pairs_file = tmp_path / "pairs.txt"
    pairs_file.write_text("".join(f"{a} {b}\n" for a, b in read_pairs(REPO / "data_samples" / "pairs.txt")[:n_pairs]))
    build, out = tmp_path / "build", tmp_path / "out"
    pairs, key, n_parts = batch.plan(str(pairs_file), str(build), str(out))
    assert n_parts == 1 and len(pairs) == n_pairs
    (build / "clips").mkdir()
    for clip in key:
        _cli("ingest", clip, "-o", build / "clips" / f"{key[clip]}.h5", "--config", config)
    part = ["part", build / "parts" / "0.pairs", "--build", build, "--out", out, "--config", config, "--time-files",
            "-o", build / "parts" / "0.done"]
    return pairs, key, build, out, part


def test_a_part_blends_its_pairs_like_blend_and_keeps_them_on_a_rerun(tmp_path, capped_config, monkeypatch):
    """Three pairs in one part: `lsopa part` writes each pair's BVH as `lsopa blend` does; run
    again, it keeps every pair without touching a file."""
    config = capped_config("solve:\n  method: linear\n")
    pairs, key, build, out, part = _planned_part(tmp_path, config, monkeypatch, 3)
    assert "3 blended, 0 kept" in _cli(*part)
    for a, b in pairs:
        _cli("blend", a, b, "-o", tmp_path / "ref.bvh", "--config", config, "--quiet")
        assert (out / f"{key[a]}--{key[b]}.bvh").read_bytes() == (tmp_path / "ref.bvh").read_bytes()
    files = {p: p.stat().st_mtime_ns for p in [*build.rglob("*"), *out.rglob("*")] if p.is_file()}
    assert "0 blended, 3 kept" in _cli(*part)
    assert {p: p.stat().st_mtime_ns for p in files if p.name != "0.done"} == \
        {p: m for p, m in files.items() if p.name != "0.done"}


def test_a_part_stopped_mid_way_keeps_the_pairs_it_finished(tmp_path, capped_config, monkeypatch):
    """`lsopa part` stopped by SIGTERM as its second pair begins (the signal sent from inside the
    process, so the moment does not race the pair's stages): it stops cleanly, without the
    stamp, and the next run blends only the other pair."""
    import signal

    config = capped_config("solve:\n  method: linear\n")
    pairs, key, build, out, part = _planned_part(tmp_path, config, monkeypatch, 2)
    first, second = (out / f"{key[a]}--{key[b]}.bvh" for a, b in pairs)
    stop_at_second = (
        "import os, runpy, signal, sys\n"
        "from lsopa_cli import pipeline\n"
        "started, run_pair = [], pipeline.run_pair\n"
        "def counted(*args, **kwargs):\n"
        "    started.append(1)\n"
        "    if len(started) == 2:\n"
        "        os.kill(os.getpid(), signal.SIGTERM)\n"
        "    return run_pair(*args, **kwargs)\n"
        "pipeline.run_pair = counted\n"
        "sys.argv = ['lsopa'] + sys.argv[1:]\n"
        "runpy.run_module('lsopa_cli', run_name='__main__')\n")
    proc = subprocess.Popen([sys.executable, "-c", stop_at_second, *map(str, part)], cwd=REPO,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM and "stopped by SIGTERM" in err
    assert first.exists() and not second.exists() and not (build / "parts" / "0.done").exists()
    assert not list(out.glob(".*"))                                    # no staged BVH left behind
    kept = first.stat().st_mtime_ns
    assert "1 blended, 1 kept" in _cli(*part)
    assert first.stat().st_mtime_ns == kept and second.exists()
