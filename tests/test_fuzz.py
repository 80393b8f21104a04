"""Fuzz: seeded mutations of real and sample clip files and of an artifact. Every outcome must be
a clean error (InputError, one line from the CLI, exit 2) or a valid clip, never a traceback, a
hang or a leftover file; a damaged artifact that still reads must give the undamaged output.

The mutations: truncation, byte flips, deleted, duplicated and swapped lines, a number replaced
by a huge, tiny, NaN or infinite one, a byte-order mark, CRLF on some lines. Seeded, so a failure
reproduces; bounded (a few hundred cases, well under the 2 minutes the suite allows).
"""

from __future__ import annotations

import re
import signal
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from lsopa_cli.cli import main
from lsopa_cli.errors import InputError
from lsopa_cli.stages.ingest import read_clip

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = ROOT / "data_samples"
CMU = ROOT.parent / "shared" / "data" / "cmu"
HANG_S = 20
NUMBER = re.compile(rb"-?\d+\.?\d*(?:e[-+]?\d+)?")
SWAPS = [b"1e308", b"-1e308", b"1e-300", b"nan", b"inf", b"-inf", b"0", b"99999999999999999999"]


def _mutate(data: bytes, rng: np.random.Generator) -> tuple[str, bytes]:
    lines = data.split(b"\n")
    kind = rng.integers(9)
    if kind == 0:
        return "truncate", data[: int(rng.integers(0, len(data)))]
    if kind == 1:
        b = bytearray(data)
        for i in rng.integers(0, len(b), int(rng.integers(1, 6))):
            b[i] = int(rng.integers(0, 256))
        return "flip", bytes(b)
    i = int(rng.integers(0, len(lines)))
    if kind == 2:
        return "delete", b"\n".join(lines[:i] + lines[i + 1:])
    if kind == 3:
        return "duplicate", b"\n".join(lines[:i + 1] + lines[i:])
    if kind == 4:
        j = int(rng.integers(0, len(lines)))
        lines[i], lines[j] = lines[j], lines[i]
        return "swap", b"\n".join(lines)
    if kind in (5, 6):
        numbers = list(NUMBER.finditer(data))
        m = numbers[int(rng.integers(0, len(numbers)))]
        return "number", data[: m.start()] + SWAPS[int(rng.integers(len(SWAPS)))] + data[m.end():]
    if kind == 7:
        return "bom", b"\xef\xbb\xbf" + data
    picked = rng.random(len(lines)) < 0.3
    return "crlf", b"\n".join(l + b"\r" if p else l for l, p in zip(lines, picked))


def _alarm(_signum, _frame):
    raise TimeoutError("hang")


def _sources():
    out = [(SAMPLES / "walk.bvh", None), (SAMPLES / "swing.bvh", None),
           (SAMPLES / "walk.amc", SAMPLES / "walk.asf"), (SAMPLES / "walk.asf", "asf")]
    if (CMU / "README.md").is_file():
        out += [(CMU / "131/131_01.bvh", None), (CMU / "02/02_02.amc", CMU / "02/02.asf"),
                (CMU / "02/02.asf", "asf")]
    return out


def _check_valid(motion):
    assert np.all(np.isfinite(motion.rotations)) and np.all(np.isfinite(motion.root_positions))
    assert motion.n_frames >= 1 and motion.fps > 0


@pytest.mark.parametrize("source,partner", _sources(), ids=lambda p: getattr(p, "name", str(p)))
def test_mutated_clips_are_clean_errors_or_valid_clips(source, partner, tmp_path):
    rng = np.random.default_rng(sum(source.name.encode()))
    data = source.read_bytes()
    old = signal.signal(signal.SIGALRM, _alarm)
    outcomes = {"error": 0, "valid": 0}
    try:
        for k in range(60):
            kind, mutated = _mutate(data, rng)
            f = tmp_path / f"m{k}{source.suffix}"
            f.write_bytes(mutated)
            if partner == "asf":            # a mutated ASF with the sample's own AMC
                clip, asf = SAMPLES / "walk.amc" if "walk" in source.name else CMU / "02/02_02.amc", f
            else:
                clip, asf = f, partner
            signal.alarm(HANG_S)
            try:
                motion, _ = read_clip(str(clip), None if asf is None else str(asf))
                _check_valid(motion)
                outcomes["valid"] += 1
            except InputError as e:
                assert "\n" not in str(e) and len(str(e)) < 400 + len(str(f)), (kind, str(e)[:500])
                outcomes["error"] += 1
            except Exception as e:   # noqa: BLE001 - any other exception is the bug this hunts
                pytest.fail(f"{source.name} {kind} mutation {k}: {e.__class__.__name__}: {e}")
            finally:
                signal.alarm(0)
    finally:
        signal.signal(signal.SIGALRM, old)
    assert outcomes["error"] > 0


def test_mutated_clips_through_the_cli_leave_no_files_behind(tmp_path):
    rng = np.random.default_rng(11)
    data = (SAMPLES / "swing.bvh").read_bytes()
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    for k in range(25):
        kind, mutated = _mutate(data, rng)
        f = tmp_path / f"c{k}.bvh"
        f.write_bytes(mutated)
        out = out_dir / f"c{k}.h5"
        r = CliRunner().invoke(main, ["ingest", str(f), "-o", str(out)])
        lines = [l for l in r.output.splitlines() if l.strip() and not l.startswith("warning:")]
        if r.exit_code == 0:
            assert out.is_file()
        else:
            assert r.exit_code == 2 and len(lines) == 1 and lines[0].startswith("lsopa: error: "), (kind, r.output)
            assert not out.exists()
        assert "Traceback" not in r.output
    assert not [p for p in out_dir.iterdir() if p.name.startswith(".")]


def test_mutated_artifacts_are_named_damaged_or_give_the_undamaged_output(tmp_path):
    from lsopa_cli.artifacts import read_artifact
    from lsopa_cli.config import load_config
    from lsopa_cli.pipeline import run_stage
    from lsopa_cli.stage_data import from_artifact

    def export_of(art):
        frames = run_stage("export", *from_artifact(art, "clip_a", "clip_b", "init", "transition", "refit"),
                           config=load_config(None))
        return frames.channel_values()

    d = tmp_path / "art"
    r = CliRunner().invoke(main, ["blend", str(SAMPLES / "walk.bvh"), str(SAMPLES / "swing.bvh"), "-o",
                                  str(tmp_path / "o.bvh"), "--keep-artifacts", str(d)])
    assert r.exit_code == 0, r.output
    good = (d / "refit.h5").read_bytes()
    reference = export_of(read_artifact(d / "refit.h5", "refit", "export"))
    rng = np.random.default_rng(5)
    damaged = 0
    for k in range(60):
        kind, mutated = _mutate(good, rng) if k % 2 else ("flip", _flip(good, rng))
        f = tmp_path / f"a{k}.h5"
        f.write_bytes(mutated)
        try:
            art = read_artifact(f, "refit", "export")
        except InputError as e:
            assert "\n" not in str(e)
            damaged += 1
            continue
        except Exception as e:   # noqa: BLE001
            pytest.fail(f"artifact {kind} mutation {k}: {e.__class__.__name__}: {e}")
        np.testing.assert_array_equal(export_of(art), reference)
    assert damaged > 30


def _flip(data: bytes, rng) -> bytes:
    b = bytearray(data)
    for i in rng.integers(0, len(b), 3):
        b[i] ^= 1 << int(rng.integers(8))
    return bytes(b)
