"""Fuzz, security classes: hostile clip names, hostile YAML, crafted HDF5 artifacts, outputs over
inputs, size bounds and terminal escapes. Every case ends in the right output or one
`lsopa: error:` line with exit 2 (no traceback, no output written, nothing overwritten); the
bombs run in one child process under a memory limit (RLIMIT_AS) and a time-out.
"""

from __future__ import annotations

import json
import os
import random
import shutil
import subprocess
import sys
import zlib
from pathlib import Path

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from lsopa_cli.artifacts import content_sha256, read_artifact
from lsopa_cli.batch import clip_keys, pair_name, read_pairs, write_input_stamps
from lsopa_cli.cli import main
from lsopa_cli.config import config_sha256, load_config
from lsopa_cli.errors import InputError
from lsopa_cli.limits import LIMITS

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = ROOT / "data_samples"
BOMB_MEMORY = 1500 << 20     # the child's address space: imports need ~600 MB, a bomb gigabytes
BOMB_TIMEOUT_S = 60


def _one_error(result, *words):
    """One `lsopa: error:` line, exit 2, no traceback; each of `words` in it."""
    lines = [l for l in result.output.splitlines() if l.strip()]
    assert result.exit_code == 2, result.output[-2000:]
    assert len(lines) == 1 and lines[0].startswith("lsopa: error: "), result.output[-2000:]
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


def _run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


# --- names ---------------------------------------------------------------------------------------

HOSTILE = ["`id>PWNED`.bvh", "$(shell touch PWNED).bvh", "a;touch PWNED.bvh", "a b.bvh", "x%y.bvh",
           "a:b.bvh", "a#b.bvh", "a$$b.bvh", "it's.bvh", "a\\b.bvh", "a\x1b[2Jb.bvh"]


@pytest.mark.parametrize("name", HOSTILE)
def test_lsopa_pairs_refuses_a_name_no_engine_can_carry(name, tmp_path):
    lib = tmp_path / "lib"
    lib.mkdir()
    shutil.copy(SAMPLES / "walk.bvh", lib / "walk.bvh")
    shutil.copy(SAMPLES / "walk.bvh", lib / name)
    out = tmp_path / "pairs.txt"
    line = _one_error(_run("pairs", lib, "--all", "-o", out), "make or a shell")
    assert "\x1b" not in line
    assert not out.exists()


def test_a_non_utf8_file_name_is_a_clean_error_everywhere(tmp_path):
    lib = tmp_path / "lib"
    lib.mkdir()
    shutil.copy(SAMPLES / "walk.bvh", lib / "walk.bvh")
    shutil.copy(SAMPLES / "walk.bvh", os.path.join(os.fsencode(lib), b"caf\xe9.bvh"))
    line = _one_error(_run("pairs", lib, "--all", "-o", tmp_path / "p.txt"), "caf\\xe9.bvh")
    pairs = tmp_path / "pairs.txt"
    pairs.write_bytes(b"lib/walk.bvh lib/caf\xe9.bvh\n")
    for command in (["batch-rules", pairs], ["table", pairs, "-o", tmp_path / "t.csv"]):
        _one_error(_run(*command), "pairs.txt:1:", "caf\\xe9.bvh")
    assert line


@pytest.mark.parametrize("name", ["`id>PWNED`.bvh", "$(id>PWNED).bvh", "a;id>PWNED", "-rf.bvh"])
def test_a_hostile_pairs_file_runs_nothing(name, tmp_path):
    pairs = tmp_path / "pairs.txt"
    pairs.write_text(f"data_samples/walk.bvh {name}\n")
    _one_error(_run("batch-rules", pairs, "--build", tmp_path / "b"), "pairs.txt:1:", "make or a shell")
    if shutil.which("make") and name.startswith("`"):     # make itself once: it stops at the rules
        r = subprocess.run(["make", "--no-print-directory", "-C", str(ROOT), "batch", f"PAIRS={pairs}",
                            f"BUILD={tmp_path}/b", f"OUT={tmp_path}/o", "VENV_STAMP=",
                            f"LSOPA={Path(sys.executable).with_name('lsopa')}"], capture_output=True, text=True,
                           cwd=tmp_path)
        assert r.returncode != 0 and "make or a shell" in r.stderr
    assert not list(tmp_path.rglob("PWNED*")) and not list(ROOT.glob("PWNED*"))


def test_pair_names_are_unique_by_construction():
    # The collision of old: a.bvh + y.bvh--c.bvh and a.bvh--y.bvh + c.bvh.
    clips = ["a.bvh", "y.bvh--c.bvh", "a.bvh--y.bvh", "c.bvh"]
    key = clip_keys(clips)
    assert pair_name(key["a.bvh"], key["y.bvh--c.bvh"]) != pair_name(key["a.bvh--y.bvh"], key["c.bvh"])
    # Any portable names: every ordered pair a different name, and each splits back to its keys.
    rng = random.Random(7)
    alphabet = "ab-_.-"
    clips = sorted({"d/" * rng.randint(0, 1) + "".join(rng.choice(alphabet) for _ in range(rng.randint(1, 5)))
                    + rng.choice([".bvh", ".amc", ".BVH"]) for _ in range(150)})
    key = clip_keys(clips)
    assert len(set(key.values())) == len(clips)
    names = {}
    for a in clips:
        for b in clips:
            if a != b:
                name = pair_name(key[a], key[b])
                assert name not in names, (a, b, names.get(name))
                names[name] = (a, b)
                assert name.split("--") == [key[a], key[b]]


def test_input_stamps_follow_the_content_not_the_mtime(tmp_path):
    clip = tmp_path / "walk.bvh"
    shutil.copy(SAMPLES / "walk.bvh", clip)
    key = clip_keys([str(clip)])
    write_input_stamps([str(clip)], key, tmp_path / "b")
    stamp = tmp_path / "b" / "inputs" / f"{key[str(clip)]}.sha256"
    os.utime(stamp, (1000, 1000))
    os.utime(clip, None)                                     # touched: same content, newer mtime
    write_input_stamps([str(clip)], key, tmp_path / "b")
    assert stamp.stat().st_mtime == 1000
    shutil.copy(SAMPLES / "swing.bvh", clip)                  # replaced by another clip ...
    os.utime(clip, (500, 500))                               # ... with an older mtime (cp -p)
    write_input_stamps([str(clip)], key, tmp_path / "b")
    assert stamp.stat().st_mtime > 1000


FAKE_LSOPA = """\
#!{python}
# A stand-in for lsopa that writes each stage's output instantly (the rules are under test, not
# the stages); the rules and config commands are the real ones.
import subprocess, sys, time
from pathlib import Path
args = sys.argv[1:]
if args[0] == "batch-rules":
    sys.exit(subprocess.call([sys.executable, "-m", "lsopa_cli", *args]))
if args[0] == "config":
    sys.exit(print("{{}}"))
out = args[args.index("-o") + 1]
if args[0] == "part":                  # each pair's BVH and time file, then the part's stamp
    from lsopa_cli.batch import read_part
    folder = Path(args[args.index("--out") + 1])
    folder.mkdir(parents=True, exist_ok=True)
    for a, b, name in read_part(args[1]):
        (folder / f"{{name}}.bvh").write_text(a + " " + b)
        (folder / f"{{name}}.bvh.time").write_text("0.0\\n")
        Path(args[args.index("--build") + 1], "pairs", name).mkdir(parents=True, exist_ok=True)
time.sleep(0.05)
Path(out).write_text(" ".join(args))
with open({log!r}, "a") as fh:
    fh.write(args[0] + " " + out + "\\n")
"""


@pytest.fixture
def fake_lsopa(tmp_path):
    log = tmp_path / "log.txt"
    script = tmp_path / "fake-lsopa"
    script.write_text(FAKE_LSOPA.format(python=sys.executable, log=str(log)))
    script.chmod(0o755)
    return script, log


def _make_batch(tmp_path, pairs, lsopa, build):
    return subprocess.Popen(["make", "--no-print-directory", "-C", str(ROOT), "-j2", "batch", f"PAIRS={pairs}",
                             f"BUILD={build}", f"OUT={tmp_path}/out", "VENV_STAMP=", f"LSOPA={lsopa}"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.mark.skipif(shutil.which("make") is None, reason="needs make")
def test_make_reruns_on_content_and_two_runs_share_a_build_folder(tmp_path, fake_lsopa):
    script, log = fake_lsopa
    lib = tmp_path / "lib"
    lib.mkdir()
    for name in ("a.bvh", "b.bvh", "c.bvh"):
        shutil.copy(SAMPLES / "walk.bvh", lib / name)
    pairs = tmp_path / "pairs.txt"
    # Two pairs a part, each part of two clips: (a c, c a), (a b, b a), (b c, c b).
    pairs.write_text("".join(f"{lib}/{x}.bvh {lib}/{y}.bvh\n" for x, y in ("ac", "ca", "ab", "ba", "bc", "cb")))
    assert len(read_pairs(pairs)) == 6
    # Two runs at once in one build folder: both succeed (no shared temp file).
    runs = [_make_batch(tmp_path, pairs, script, tmp_path / "build") for _ in range(2)]
    for run in runs:
        out, err = run.communicate(timeout=120)
        assert run.returncode == 0, out + err
    assert len(list((tmp_path / "out" / "batch").glob("*.bvh"))) == 6
    assert not list((tmp_path / "build").rglob("*.tmp"))
    log.write_text("")
    b = lib / "b.bvh"
    shutil.copy(SAMPLES / "swing.bvh", b)
    os.utime(b, (1000, 1000))                   # another clip, an older mtime: cp -p
    run = _make_batch(tmp_path, pairs, script, tmp_path / "build")
    out, err = run.communicate(timeout=120)
    assert run.returncode == 0, out + err
    done = log.read_text().split()
    assert done[::2].count("ingest") == 1 and "b_bvh.h5" in done[1]
    assert done[::2].count("part") == 2       # the 2 parts holding b, not the third


# --- YAML ------------------------------------------------------------------------------------------

def _alias_bomb(levels: int = 9) -> str:
    lines = ["x0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    for i in range(1, levels):
        lines.append(f"x{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    return "\n".join(lines) + f"\ninit:\n  q: *a{levels - 1}\n"


YAML_CASES = {
    "duplicate key": ("init:\n  q: 3\n  q: 4\n", "config.yaml:3:", "given twice"),
    "duplicate section": ("fit:\n  w: 1.0\nfit:\n  w: 2.0\n", "given twice"),
    "deep nesting": ("init:\n  q: " + "[" * 20000 + "]" * 20000 + "\n", "nested more than"),
    "deep mappings": ("a:\n" + "".join(" " * i + "b:\n" for i in range(1, 300)), "nested more than"),
    "huge value quoted short": ("init:\n  q: [" + ", ".join(["1"] * 5000) + "]\n", "a list of 5000 items"),
    "long string quoted short": ("solve:\n  method: " + "x" * 100000 + "\n", "must be one of"),
    "model_fps unbounded": ("init:\n  model_fps: 1000000\n", "at most 240"),
}


@pytest.mark.parametrize("case", sorted(YAML_CASES))
def test_hostile_yaml_is_one_short_error(case, tmp_path):
    text, *words = YAML_CASES[case]
    config = tmp_path / "config.yaml"
    config.write_text(text)
    line = _one_error(_run("config", "--config", config), *words)
    assert len(line) < 400


def test_a_small_alias_reuse_is_fine(tmp_path):
    config = tmp_path / "config.yaml"
    config.write_text("fit:\n  bounds:\n    alpha: &b [0.001, 1000.0]\n    beta: *b\n    w: *b\n")
    assert load_config(config)["fit"]["bounds"]["w"] == [0.001, 1000.0]


def test_config_and_pairs_files_that_never_end_are_refused(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for bad in (fifo, "/dev/zero"):
        _one_error(_run("config", "--config", bad), "not a regular file")
        _one_error(_run("batch-rules", bad), "not a regular file")
    big = tmp_path / "big.yaml"
    with open(big, "wb") as fh:
        fh.truncate(LIMITS.config_bytes + 1)
    _one_error(_run("config", "--config", big), "limit")


# --- bombs, in a child process with bounded memory and time ------------------------------------

CHILD = """\
import json, resource, sys
resource.setrlimit(resource.RLIMIT_AS, ({memory}, {memory}))
from click.testing import CliRunner
from lsopa_cli.cli import main
results = []
for args in json.loads(sys.argv[1]):
    r = CliRunner().invoke(main, args)
    results.append([r.exit_code, r.output, repr(r.exception) if r.exit_code not in (0, 2) else ""])
print(json.dumps(results))
"""


def _bombs(cases: list[list[str]]) -> list:
    """Run each CLI command in one child limited to BOMB_MEMORY and BOMB_TIMEOUT_S."""
    code = CHILD.format(memory=BOMB_MEMORY)
    done = subprocess.run([sys.executable, "-c", code, json.dumps(cases)], capture_output=True, text=True,
                          timeout=BOMB_TIMEOUT_S, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.splitlines()[-1])


@pytest.fixture(scope="module")
def refit_file(capped_blend):
    """A latent method's refit artifact, its blend's BVH and other artifacts next to it (the shared
    capped-fit blend, conftest): the artifacts, not the fit, are under test."""
    return capped_blend / "refit.h5"


def _copy(src, tmp_path, name):
    shutil.copy(src, tmp_path / name)
    return tmp_path / name


def test_bombs_are_refused_within_bounded_memory_and_time(refit_file, tmp_path):
    clip = refit_file.parent / "a.h5"
    cases, words = [], []

    def case(path, *expect):
        cases.append(["inspect", str(path)])
        words.append(expect)

    # A 1 MB file declaring an empty 16 GiB dataset.
    with h5py.File(_copy(clip, tmp_path, "empty16g.h5"), "r+") as fh:
        fh["clip"].create_dataset("pad", shape=(1 << 31,), dtype="f8")
    case(tmp_path / "empty16g.h5", "declare", "bytes")
    # The clip itself declaring a million frames.
    with h5py.File(_copy(clip, tmp_path, "long.h5"), "r+") as fh:
        del fh["clip/rotations"]
        fh["clip"].create_dataset("rotations", shape=(1_000_000, 24, 3, 3), dtype="f8")
    case(tmp_path / "long.h5", "1,000,000 frames")
    # A compressed bomb: 256 MB of zeros in 32 gzip chunks of 8 kB each.
    with h5py.File(_copy(clip, tmp_path, "zip.h5"), "r+") as fh:
        ds = fh["clip"].create_dataset("zeros", shape=(32 << 20,), dtype="f8", chunks=(1 << 20,), compression="gzip")
        packed = zlib.compress(bytes(8 << 20))
        for i in range(32):
            ds.id.write_direct_chunk((i << 20,), packed)
    assert (tmp_path / "zip.h5").stat().st_size < 2 << 20
    case(tmp_path / "zip.h5", "declare")
    # External storage on a FIFO (would block forever), on another file (would read it).
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    secret = tmp_path / "secret"
    secret.write_bytes(bytes(80))
    for name, target in (("extfifo.h5", fifo), ("extfile.h5", secret)):
        with h5py.File(_copy(clip, tmp_path, name), "r+") as fh:
            fh["clip"].create_dataset("ext", shape=(10,), dtype="f8", external=[(str(target), 0, 80)])
        case(tmp_path / name, "outside the file")
    # External and soft links.
    with h5py.File(tmp_path / "other.h5", "w") as fh:
        fh["x"] = np.zeros(3)
    with h5py.File(_copy(clip, tmp_path, "elink.h5"), "r+") as fh:
        fh["clip/x"] = h5py.ExternalLink(str(tmp_path / "other.h5"), "/x")
    case(tmp_path / "elink.h5", "ExternalLink")
    with h5py.File(_copy(clip, tmp_path, "slink.h5"), "r+") as fh:
        fh["clip/x"] = h5py.SoftLink("/clip")
    case(tmp_path / "slink.h5", "SoftLink")
    # A virtual dataset assembled from another file.
    layout = h5py.VirtualLayout(shape=(3,), dtype="f8")
    layout[:] = h5py.VirtualSource(str(tmp_path / "other.h5"), "x", shape=(3,))
    with h5py.File(_copy(clip, tmp_path, "vds.h5"), "r+") as fh:
        fh["clip"].create_virtual_dataset("v", layout)
    case(tmp_path / "vds.h5", "outside the file")
    # Not numbers; nested too deep; the artifact itself a FIFO.
    with h5py.File(_copy(clip, tmp_path, "strings.h5"), "r+") as fh:
        fh["clip"].create_dataset("s", data=np.array([b"x" * 10] * 3, dtype=h5py.string_dtype()))
    case(tmp_path / "strings.h5", "not numbers")
    with h5py.File(_copy(clip, tmp_path, "deep.h5"), "r+") as fh:
        fh.create_group("clip/" + "/".join(["g"] * 20))
    case(tmp_path / "deep.h5", "nested deeper")
    case(fifo, "not a regular file")
    # A config alias bomb (a few hundred bytes, 10^9 values expanded).
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text(_alias_bomb())
    assert bomb.stat().st_size < 600
    cases.append(["config", "--config", str(bomb)])
    words.append(("alias",))
    # A clip whose header declares a million frames.
    text = (SAMPLES / "walk.bvh").read_text()
    head, _, _ = text.partition("Frames:")
    frame_time = text.split("Frame Time:")[1].split("\n")[0].strip()
    (tmp_path / "long.bvh").write_text(f"{head}Frames: 1000000\nFrame Time: {frame_time}\n0 0 0\n")
    cases.append(["ingest", str(tmp_path / "long.bvh"), "-o", str(tmp_path / "long-out.h5")])
    words.append(("1,000,000 frames", "at most 100,000"))
    # A preview strip of 100,000 figures.
    cases.append(["preview", str(refit_file.parent / "o.bvh"), "-o", str(tmp_path / "p.png"), "--frames", "100000"])
    words.append(("--frames must be 1 to",))

    for args, expect, (code, output, exc) in zip(cases, words, _bombs(cases)):
        lines = [l for l in output.splitlines() if l.strip()]
        assert code == 2 and len(lines) == 1 and lines[0].startswith("lsopa: error: "), (args, output, exc)
        assert all(w in lines[0] for w in expect), (args, lines[0])
    assert not (tmp_path / "long-out.h5").exists() and not (tmp_path / "p.png").exists()


# --- resealed artifacts ------------------------------------------------------------------------------

def _reseal(art):
    """Recompute the checksum after an edit, as an attacker who knows the format would."""
    from lsopa_cli.artifacts import _plain, _read_group

    with h5py.File(art, "r+") as fh:
        meta = {k: _plain(v) for k, v in fh.attrs.items()}
        groups = {name: _read_group(fh[name]) for name in fh}
        fh.attrs["content_sha256"] = content_sha256(meta, groups)


def _set(key, value):
    def edit(fh):
        if key in fh.attrs or "/" not in key:
            fh.attrs[key] = value
        else:
            group, name = key.rsplit("/", 1)
            if name in fh[group].attrs:
                fh[group].attrs[name] = value
            else:
                data = value(fh[key][()]) if callable(value) else value
                del fh[key]
                fh[group].create_dataset(name, data=data)
    return edit


def _stage_config(value):
    def edit(fh):
        fh.attrs["stage_config"] = value
        try:
            fh.attrs["config_sha256"] = config_sha256(json.loads(value))
        except ValueError:
            pass
    return edit


RESEALED = {
    "joint_names not JSON": (_set("clip_a/joint_names", "Hips, Spine"), "joint_names"),
    "joint_names a mapping": (_set("clip_a/joint_names", '{"a": 1}'), "joint_names"),
    "joint_names too few": (_set("clip_a/joint_names", '["Hips"]'), "joint_names"),
    "channels unknown": (_set("clip_b/channels", json.dumps([["Wrotation"]] * 24)), "channels"),
    "inputs not JSON": (_set("inputs", "[{"), "inputs"),
    "inputs wrong type": (_set("inputs", '[{"path": 3}]'), "inputs"),
    "end_site_joints out of range": (_set("clip_a/end_site_joints", lambda a: a + 1000), "end_site_joints"),
    "end_site_joints repeated": (_set("clip_a/end_site_joints", lambda a: np.zeros_like(a)), "end_site_joints"),
    "rotations scaled by 1e6": (_set("clip_a/rotations", lambda a: a * 1e6), "not rotations"),
    "rotations zero": (_set("clip_b/rotations", lambda a: a * 0), "not rotations"),
    "rotations reflected": (_set("clip_b/rotations", lambda a: -a), "not rotations"),
    "reference not rotations": (_set("init/spec/reference", lambda a: a * 2), "reference"),
    "root far away": (_set("clip_a/root_positions", lambda a: a + 1e9), "root_positions"),
    "init starts out of range": (_set("init/starts", lambda a: a + 10 ** 6), "init/starts"),
    "keep not 0/1": (_set("init/spec/keep", lambda a: a * 3), "keep"),
    "alpha negative": (_set("model/alpha", lambda a: -a), "model/alpha"),
    "model_fps huge": (_set("init/model_fps", 1e9), "model_fps"),
    "stage_config empty": (_stage_config("{}"), "stage_config"),
    "stage_config not JSON": (_stage_config("{refit"), "stage_config"),
    "stage_config bad value": (_stage_config(json.dumps({
        "fit": {**load_config(None)["fit"], "max_iter": -5}, "refit": {"max_iter": 3000}})), "fit.max_iter"),
    "stage_config missing key": (_stage_config(json.dumps({
        "fit": load_config(None)["fit"], "refit": {}})), "max_iter"),
    "config hash mismatch": (_set("config_sha256", "0" * 64), "config_sha256"),
    "tool_version a number": (_set("tool_version", 3), "tool_version"),
}


@pytest.mark.parametrize("case", sorted(RESEALED))
def test_a_resealed_artifact_is_refused_by_every_reader(case, refit_file, tmp_path):
    edit, word = RESEALED[case]
    art = _copy(refit_file, tmp_path, "r.h5")
    with h5py.File(art, "r+") as fh:
        edit(fh)
    _reseal(art)
    out = tmp_path / "o.bvh"
    for command in (["export", art, "-o", out], ["inspect", art]):
        _one_error(_run(*command), "damaged artifact", word)
    assert not out.exists()


@pytest.mark.parametrize("edit, word", [
    (lambda g: g.attrs.__setitem__("exit_frame", 10 ** 6), "exit_frame"),
    (lambda g: g.attrs.__setitem__("entry_frame", -1), "entry_frame"),
    (lambda g: g.attrs.__delitem__("entry_frame"), "without the other"),
])
def test_a_resealed_search_cut_outside_the_clips_is_refused(tmp_path, edit, word):
    """export slices A and B at the transition's exit and entry frames (solve.search): a cut
    outside the clips is named, not sliced."""
    d = tmp_path / "art"
    r = _run("blend", SAMPLES / "walk.bvh", SAMPLES / "swing.bvh", "-o", tmp_path / "b.bvh", "--method", "slerp",
             "--search", "0.5", "--keep-artifacts", d, "--quiet")
    assert r.exit_code == 0, r.output
    art = d / "refit.h5"
    with h5py.File(art, "r+") as fh:
        assert "exit_frame" in fh["transition"].attrs
        edit(fh["transition"])
    _reseal(art)
    out = tmp_path / "o.bvh"
    _one_error(_run("export", art, "-o", out), "damaged artifact", word)
    assert not out.exists()


def test_a_resealed_clip_is_refused_by_init(refit_file, tmp_path):
    art = _copy(refit_file.parent / "a.h5", tmp_path, "a.h5")
    with h5py.File(art, "r+") as fh:
        fh["clip"].attrs["joint_names"] = "not json"
    _reseal(art)
    _one_error(_run("init", art, refit_file.parent / "b.h5", "-o", tmp_path / "i.h5"), "joint_names")
    assert not (tmp_path / "i.h5").exists()


def test_the_real_artifacts_pass_every_check(refit_file):
    for name, stage in (("a", "ingest"), ("init", "init"), ("model", "fit"), ("transition", "solve"),
                        ("refit", "refit")):
        assert read_artifact(refit_file.parent / f"{name}.h5", stage, "test").stage == stage


# --- outputs over inputs ------------------------------------------------------------------------------

def test_no_output_replaces_an_input(tmp_path):
    for name in ("walk.bvh", "walk.amc", "walk.asf", "swing.bvh"):
        shutil.copy(SAMPLES / name, tmp_path / name)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    bvh, amc, asf = tmp_path / "walk.bvh", tmp_path / "walk.amc", tmp_path / "walk.asf"
    config = tmp_path / "c.yaml"
    config.write_text("init:\n  q: 3\n")
    before["c.yaml"] = config.read_bytes()
    cases = [
        (["ingest", bvh, "-o", tmp_path / "w.h5", "--time-file", bvh], "--time-file"),
        (["ingest", amc, "-o", asf], "walk.asf"),                     # the ASF found next to the AMC
        (["ingest", amc, "-o", tmp_path / "w.h5", "--time-file", asf], "walk.asf"),
        (["ingest", bvh, "-o", tmp_path / "w.h5", "--time-file", tmp_path / "w.h5"], "--time-file"),
        (["ingest", bvh, "-o", config, "--config", config], "c.yaml"),
        (["blend", bvh, tmp_path / "swing.bvh", "-o", amc.with_suffix(".asf"), "--asf-a", asf], "walk.asf"),
    ]
    for args, word in cases:
        _one_error(_run(*args), "would overwrite", word)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.name in before} == before
    assert not (tmp_path / "w.h5").exists()


def test_pairs_and_table_outputs_never_replace_the_library_or_the_pairs_file(tmp_path):
    lib = tmp_path / "lib"
    (lib / "sub").mkdir(parents=True)
    for name in ("a.bvh", "b.bvh", "sub/c.bvh"):
        shutil.copy(SAMPLES / "walk.bvh", lib / name)
    clip = (lib / "b.bvh").read_bytes()
    _one_error(_run("pairs", lib, "--all", "-o", lib / "b.bvh"), "a clip of the library")
    _one_error(_run("pairs", lib, "--all", "-o", lib / "sub" / "c.bvh"), "a clip of the library")
    _one_error(_run("pairs", tmp_path, "--from", lib / "a.bvh", "--to", lib, "-o", lib / "a.bvh"), "would overwrite")
    assert (lib / "b.bvh").read_bytes() == clip
    pairs = tmp_path / "pairs.txt"
    assert _run("pairs", lib, "--all", "-o", pairs).exit_code == 0
    text = pairs.read_text()
    _one_error(_run("table", pairs, "-o", pairs), "would overwrite")
    json_pairs = tmp_path / "pairs.json"
    shutil.copy(pairs, json_pairs)
    _one_error(_run("table", json_pairs, "-o", tmp_path / "pairs.csv"), "the table's JSON")
    assert pairs.read_text() == text and json_pairs.read_text() == text


# --- terminal escapes -------------------------------------------------------------------------------------

def test_strings_from_files_reach_the_terminal_escaped(refit_file, tmp_path):
    # inspect: an attribute (a resealed source path) holding clear-screen and clipboard writes.
    art = _copy(refit_file.parent / "a.h5", tmp_path, "a.h5")
    evil = "walk\x1b[2J\x1b]52;c;cHduZWQ=\x07.bvh"
    with h5py.File(art, "r+") as fh:
        fh["clip"].attrs["source_path"] = evil
    _reseal(art)
    r = _run("inspect", art)
    assert r.exit_code == 0 and "\x1b" not in r.output and "\x07" not in r.output
    assert "walk\\x1b[2J" in r.output
    # A warning naming joints: init warns when A and B name their joints differently.
    renamed = tmp_path / "renamed.bvh"
    renamed.write_text((SAMPLES / "walk.bvh").read_text().replace("lfemur", "lfemur\x1b[2J\x9b31m"))
    for clip, out in ((renamed, "r.h5"), (SAMPLES / "walk.bvh", "w.h5")):
        assert _run("ingest", clip, "-o", tmp_path / out).exit_code == 0
    r = subprocess.run([sys.executable, "-m", "lsopa_cli", "init", str(tmp_path / "r.h5"), str(tmp_path / "w.h5"),
                        "-o", str(tmp_path / "i.h5")], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert "warning:" in r.stderr and "lfemur\\x1b[2J\\x9b31m" in r.stderr
    assert "\x1b" not in r.stderr and "\x9b" not in r.stderr
    # An error naming a file.
    bad = tmp_path / "bad\x1b[2J.bvh"
    bad.write_text("HIERARCHY\n")
    line = _one_error(_run("ingest", bad, "-o", tmp_path / "x.h5"))
    assert "\x1b" not in line and "bad\\x1b[2J.bvh" in line


def test_read_pairs_is_linear(tmp_path, monkeypatch):
    # 60,000 pairs (the old reader's quadratic check took over 30 s on 50,000): every pair, in
    # order; `lsopa pairs`' own layout read without the line-by-line path, and any other
    # layout checking each distinct path once, not once a line.
    from lsopa_cli import batch

    pairs = tmp_path / "pairs.txt"
    n = 60_000
    lines = [f"lib/c{i % 1000}.bvh lib/d{i}.bvh" for i in range(n)]
    pairs.write_text("".join(f"{line}\n" for line in lines))
    by_line = batch._read_pairs_by_line

    def refuse(*args):
        raise AssertionError("the line-by-line path")
    monkeypatch.setattr(batch, "_read_pairs_by_line", refuse)
    got = read_pairs(pairs)
    assert len(got) == n and got[-1] == (f"lib/c{(n - 1) % 1000}.bvh", f"lib/d{n - 1}.bvh")
    monkeypatch.setattr(batch, "_read_pairs_by_line", by_line)
    checked = []
    check = batch.check_path
    monkeypatch.setattr(batch, "check_path", lambda field, *a: checked.append(field) or check(field, *a))
    pairs.write_text("".join(f"{line}  # a comment\n" for line in lines))     # not the layout of lsopa pairs
    assert read_pairs(pairs) == got
    assert len(checked) == len(set(checked)) == 1000 + n
    with pytest.raises(InputError, match=r"pairs.txt:3: .*twice"):
        pairs.write_text("a.bvh b.bvh\nb.bvh a.bvh\na.bvh b.bvh\n")
        read_pairs(pairs)
