"""The readers' bulk paths (one numpy parse of every number) against a plain reference parse
written here (str.split and float(), a line at a time), on files built from the samples with
CRLF, a byte-order mark and odd whitespace. A file the bulk path takes gives exactly the
reference's values; one it declines is read line by line and gives them too, or the same error."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lsopa_cli.errors import InputError
from lsopa_cli.fileio import read_text
from lsopa_cli.formats import asfamc, bvh
from lsopa_cli.formats.bvh import read_bvh

SAMPLES = Path(__file__).resolve().parents[2] / "data_samples"
BOM = "\ufeff"


def _amc_reference(text: str) -> dict[str, np.ndarray]:
    """{bone: [F, n] values}: every line after the header split on whitespace, float() each."""
    rows: dict[str, list] = {}
    started = False
    for line in text.lstrip(BOM).splitlines():
        tok = line.split()
        if not tok or tok[0][0] in "#:":
            continue
        if tok[0].isdigit():
            started = True
            continue
        assert started
        rows.setdefault(tok[0], []).append([float(t) for t in tok[1:]])
    return {bone: np.array(v, dtype=np.float64) for bone, v in rows.items()}


def _bvh_reference(text: str) -> np.ndarray:
    lines = text.lstrip(BOM).splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip().startswith("Frame Time")) + 1
    return np.array([[float(t) for t in line.split()] for line in lines[start:] if line.split()])


AMC_TEXT = (SAMPLES / "walk.amc").read_text()
HEADER, _, FRAMES = AMC_TEXT.partition("\n1\n")
FRAMES = "1\n" + FRAMES


def _odd(frames: str, how: str) -> str:
    """The frame block with one kind of oddity the bulk path must not misread."""
    lines = frames.split("\n")
    if how == "tabs":
        return "\n".join(line.replace(" ", "\t", 1) if i % 7 == 3 else line for i, line in enumerate(lines))
    if how == "doubled":
        return "\n".join(line.replace(" ", "  ") if i % 5 == 2 else line for i, line in enumerate(lines))
    if how == "leading":
        return "\n".join("  " + line if i % 9 == 4 else line for i, line in enumerate(lines))
    if how == "trailing":
        return "\n".join(line + " \t" if i % 4 == 1 else line for i, line in enumerate(lines))
    if how == "blank lines":
        return "\n".join(line + "\n" if i % 11 == 6 else line for i, line in enumerate(lines))
    if how == "mixed ends":
        return "".join(line + ("\r\n" if i % 3 else "\n") for i, line in enumerate(lines))
    raise ValueError(how)


def _amc_values(make_file, name: str, text: str, crlf: bool = False):
    asf = asfamc.parse_asf(SAMPLES / "walk.asf")
    path = make_file(name, text, crlf=crlf)
    ndof = {"root": len(asf.root_order)} | {n: len(b.dofs) for n, b in asf.bones.items() if b.dofs}
    bulk = asfamc._parse_regular_amc(read_text(path)[0], ndof, asf.angle_deg)
    values, deg = asfamc._parse_amc(path, asf)
    return bulk, values, deg


@pytest.mark.parametrize("crlf,bom", [(False, False), (True, False), (False, True), (True, True)])
def test_the_bulk_amc_path_takes_plain_files_and_gives_the_reference_values(make_file, crlf, bom):
    text = (BOM if bom else "") + AMC_TEXT
    bulk, values, deg = _amc_values(make_file, "w.amc", text, crlf)
    assert bulk is not None, "a plain file (LF or CRLF, with or without a BOM) is read in bulk"
    reference = _amc_reference(text)
    assert deg and set(bulk[0]) == set(values) == set(reference)
    for bone, v in reference.items():
        assert bulk[0][bone].dtype == np.float64 and np.array_equal(bulk[0][bone], v), bone
        assert np.array_equal(values[bone], v), bone


@pytest.mark.parametrize("how", ["tabs", "doubled", "leading", "trailing", "blank lines", "mixed ends"])
def test_odd_whitespace_in_an_amc_gives_the_reference_values(make_file, how):
    text = HEADER + "\n" + _odd(FRAMES, how)
    bulk, values, _ = _amc_values(make_file, "odd.amc", text)
    reference = _amc_reference(text)
    for bone, v in reference.items():
        assert np.array_equal(values[bone], v), (how, bone)
        if bulk is not None:
            assert np.array_equal(bulk[0][bone], v), (how, bone)


def test_a_value_moved_between_two_lines_of_a_bone_is_an_error_not_a_shifted_read(make_file):
    """Totals that still add up (one line a value short, the next frame's line of the same bone
    one over) must not be read as rows shifted by one value."""
    lines = FRAMES.split("\n")
    k = next(i for i in range(1, len(lines)) if lines[i].isdigit())       # lines a frame
    first, second = 1, 1 + k                                             # root in frames 1 and 2
    moved = lines[first].rsplit(" ", 1)
    lines[first], lines[second] = moved[0], lines[second] + " " + moved[1]
    path = make_file("moved.amc", HEADER + "\n" + "\n".join(lines))
    with pytest.raises(InputError, match="expected 6 values for bone 'root'"):
        asfamc._parse_amc(path, asfamc.parse_asf(SAMPLES / "walk.asf"))


def test_bone_lines_in_another_order_in_one_frame_give_the_reference_values(make_file):
    lines = FRAMES.split("\n")
    k = next(i for i in range(1, len(lines)) if lines[i].isdigit())
    lines[k + 2], lines[k + 3] = lines[k + 3], lines[k + 2]              # frame 2: two bones swapped
    text = HEADER + "\n" + "\n".join(lines)
    bulk, values, _ = _amc_values(make_file, "swapped.amc", text)
    assert bulk is None
    for bone, v in _amc_reference(text).items():
        assert np.array_equal(values[bone], v), bone


BVH_TEXT = (SAMPLES / "walk.bvh").read_text()
BVH_HEAD, _, BVH_ROWS = BVH_TEXT.partition("Frame Time: 0.008333333333333333\n")
BVH_HEAD += "Frame Time: 0.008333333333333333\n"


def _bvh_bulk(path) -> np.ndarray | None:
    lines = read_text(path, "BVH file")[0].splitlines()
    h = bvh._validate(lines, str(path))
    return bvh._bulk_motion_values(lines[h.motion_start:], h.n_frames, sum(len(c) for c in h.channels))


@pytest.mark.parametrize("crlf,bom", [(False, False), (True, False), (False, True), (True, True)])
def test_the_bulk_bvh_path_takes_plain_files_and_gives_the_reference_values(make_file, crlf, bom):
    text = (BOM if bom else "") + BVH_TEXT
    path = make_file("w.bvh", text, crlf=crlf)
    bulk = _bvh_bulk(path)
    assert bulk is not None
    reference = _bvh_reference(text)
    assert np.array_equal(bulk, reference) and np.array_equal(read_bvh(path).channel_values, reference)


@pytest.mark.parametrize("how", ["tabs", "doubled", "leading", "trailing", "blank lines", "mixed ends"])
def test_odd_whitespace_in_a_bvh_gives_the_reference_values(make_file, how):
    text = BVH_HEAD + _odd(BVH_ROWS.rstrip("\n"), how)
    path = make_file("odd.bvh", text)
    reference = _bvh_reference(text)
    assert np.array_equal(read_bvh(path).channel_values, reference), how
    bulk = _bvh_bulk(path)
    assert bulk is None or np.array_equal(bulk, reference), how


def test_a_value_moved_between_two_bvh_rows_is_an_error(make_file):
    rows = BVH_ROWS.rstrip("\n").split("\n")
    head, last = rows[0].rsplit(" ", 1)
    rows[0], rows[1] = head, rows[1] + " " + last
    path = make_file("moved.bvh", BVH_HEAD + "\n".join(rows) + "\n")
    with pytest.raises(InputError, match="channel values"):
        read_bvh(path)
