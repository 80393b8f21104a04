"""Counts and numbers in headers that str.isdigit()/float() accept but int() or a BVH reader
would not ('Frames: ²', 'CHANNELS ² ...', 'Frame Time: 0.00_8'): one `lsopa: error:
FILE:LINE:` line, exit 2, no traceback, for ingest and for `lsopa pairs` over a library."""

from pathlib import Path

import pytest
from click.testing import CliRunner

from lsopa_cli.cli import main

SAMPLES = Path(__file__).resolve().parents[2] / "data_samples"


def one_error_line(args, *expect):
    result = CliRunner().invoke(main, [str(a) for a in args])
    assert result.exit_code == 2, result.output
    lines = [l for l in result.output.splitlines() if l.strip() and not l.startswith("warning:")]
    assert len(lines) == 1 and lines[0].startswith("lsopa: error: "), result.output
    assert "Traceback" not in result.output
    for text in expect:
        assert text in lines[0], lines[0]
    return lines[0]


def bvh_with(tmp_path, old, new, name="odd.bvh"):
    text = (SAMPLES / "walk.bvh").read_text()
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    line = text[:text.index(old)].count("\n") + 1
    return path, line


FRAMES = "Frames: 480"


@pytest.mark.parametrize("old,new,what", [
    (FRAMES, "Frames: ²", "Frames: n"),
    (FRAMES, "Frames: ①②", "Frames: n"),
    (FRAMES, "Frames: 4_80", "Frames: n"),
    ("CHANNELS 3 ", "CHANNELS ³ ", "CHANNELS n"),
    ("Frame Time: ", "Frame Time: 0.0_", "Frame Time"),
    ("Frame Time: ", "Frame Time: ٠", "Frame Time"),
])
def test_bvh_odd_counts_and_numbers(tmp_path, old, new, what):
    path, line = bvh_with(tmp_path, old, new)
    one_error_line(["ingest", path, "-o", tmp_path / "a.h5"], f"{path}:{line}:", what)
    assert not (tmp_path / "a.h5").exists()


def test_amc_superscript_frame_number(tmp_path):
    asf = tmp_path / "walk.asf"
    asf.write_text((SAMPLES / "walk.asf").read_text())
    lines = (SAMPLES / "walk.amc").read_text().splitlines()
    second = lines.index("2")
    lines[second] = "²"
    amc = tmp_path / "walk.amc"
    amc.write_text("\n".join(lines) + "\n")
    one_error_line(["ingest", amc, "--asf", asf, "-o", tmp_path / "a.h5"], f"{amc}:{second + 1}:")


def test_pairs_over_a_library_with_a_superscript_count(tmp_path):
    lib = tmp_path / "lib"
    lib.mkdir()
    (lib / "swing.bvh").write_text((SAMPLES / "swing.bvh").read_text())
    path, line = bvh_with(lib, FRAMES, "Frames: ²")
    one_error_line(["pairs", lib, "--all", "-o", tmp_path / "pairs.txt"], f"{path}:{line}:", "Frames: n")
    assert not (tmp_path / "pairs.txt").exists()
