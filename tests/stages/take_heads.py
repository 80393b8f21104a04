"""The first frames of a real take, read cheaply: a copy of the file cut after `n` frames (BVH or
AMC text), cached per (file, n) for the test session."""

from __future__ import annotations

import functools
import re
import tempfile
from pathlib import Path

from lsopa_cli.formats.asfamc import default_asf_path, load_asfamc
from lsopa_cli.formats.bvh import read_bvh

_DIR = tempfile.TemporaryDirectory(prefix="lsopa-heads-")


def _cut_bvh(text: str, n: int) -> str:
    head, motion = re.split(r"(?m)^MOTION\s*$", text, maxsplit=1)
    lines = motion.strip("\r\n").splitlines()
    frames = [ln for ln in lines[2:] if ln.strip()][:n]
    return head + "MOTION\n" + f"Frames: {len(frames)}\n" + lines[1] + "\n" + "\n".join(frames) + "\n"


def _cut_amc(text: str, n: int) -> str:
    out = []
    for line in text.splitlines():
        if line.strip().isdigit() and int(line) > n:
            break
        out.append(line)
    return "\n".join(out) + "\n"


@functools.cache
def head_file(path: Path, n: int) -> Path:
    """A copy of the BVH or AMC file at `path` cut after its first `n` frames."""
    text = path.read_text()
    cut = Path(_DIR.name) / f"{path.parent.name}-{n}" / path.name
    cut.parent.mkdir(parents=True, exist_ok=True)
    cut.write_text(_cut_bvh(text, n) if path.suffix == ".bvh" else _cut_amc(text, n))
    return cut


@functools.cache
def take_head(path: Path, n: int, fps: float | None = None):
    """The Motion of the first `n` frames of the BVH or AMC take at `path` (an AMC's ASF is the
    one next to it, as the readers find it)."""
    cut = head_file(path, n)
    if path.suffix == ".bvh":
        return read_bvh(cut, fps=fps)
    return load_asfamc(cut, default_asf_path(path), fps=fps or 120.0)
