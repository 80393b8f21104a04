"""Clip file formats (BVH; CMU ASF/AMC), the registry that picks a file's reader, and the bounds
every number read from them must keep.

An input format is a module here with a reader, plus one :class:`Format` line in ``FORMATS``:
ingest (``read_clip``), ``lsopa pairs`` and the messages listing the supported kinds all ask
the registry, never the file name themselves.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..errors import InputError

from .cmu_rates import FPS_OPTION  # noqa: F401  (the readers' notes' placeholder for the rate option)

MIN_FPS, MAX_FPS = 1.0, 1000.0   # a frame rate outside this is a damaged header or a wrong --fps
MAX_VALUE = 1e6                  # no offset, position (file units) or angle (degrees) is larger


def is_count(token: str) -> bool:
    """A plain count in ASCII digits, which int() reads: str.isdigit() alone also says yes to
    superscripts and other digit-like characters ('²', '①') that int() refuses."""
    return token.isascii() and token.isdigit()


def is_plain_number(token: str) -> bool:
    """ASCII and no '_': float() also reads '1_000' and other scripts' digits, which no
    motion file writes and bvhio would not read the same way."""
    return token.isascii() and "_" not in token


def parse_numbers(text: str | bytes, count: int) -> np.ndarray | None:
    """`text`'s whitespace-separated numbers as float64, in one numpy pass (the readers' bulk
    path), when it holds exactly `count` of them, each plain (ASCII digits, sign, point and
    exponent: no '_', hex, nan or inf), finite and at most MAX_VALUE in magnitude; otherwise
    None, and the reader takes its line-by-line path, which says what is wrong where. Each
    number is rounded to the nearest float64, as float() rounds it."""
    if not text.isascii() or ("_" if isinstance(text, str) else b"_") in text:
        return None
    try:
        with warnings.catch_warnings():       # older numpy warns where newer raises: stop either way
            warnings.simplefilter("error", DeprecationWarning)
            values = np.fromstring(text, dtype=np.float64, sep=" ")
    except (ValueError, DeprecationWarning):
        return None
    # The extremes alone (no |values| array); a nan makes both comparisons false, as does an inf.
    if values.size != count or count and not (-MAX_VALUE <= values.min() and values.max() <= MAX_VALUE):
        return None
    return values


class Companion(NamedTuple):
    """A second file a clip needs (an AMC's ASF skeleton). Given with ``--asf``, else found by
    ``find(clip path) -> Path``; ingest records it as ``<suffix without dot>_path``/``_sha256``."""
    suffix: str
    find: Callable


class Format(NamedTuple):
    """One input format. ``read(path, *, companion=None, fps=None) -> (Motion, info)``: the
    companion path (None: the reader finds it, or the format has none) and a frame rate that
    overrides the file's; ``info`` holds ``notes`` (warnings for the user) and any facts to keep
    in the clip artifact.
    ``parents(path)``: the skeleton's parents list read cheaply (header only) for ``lsopa pairs``;
    None reads the whole clip."""
    name: str                        # recorded as the clip artifact's source_format
    suffixes: tuple[str, ...]        # lower case, with the dot, as Path.suffix gives them
    read: Callable
    companion: Companion | None = None
    parents: Callable | None = None
    label: str = ""                  # who names files this way, in the CLI help ("CMU")


def format_of(path) -> Format:
    """The registered format of a clip, by its (case-insensitive) suffix; InputError if none."""
    suffix = Path(path).suffix.lower()
    for fmt in FORMATS:
        if suffix in fmt.suffixes:
            return fmt
    raise InputError(f"unknown clip type '{suffix}' (expected {kinds()})", str(path))


def suffixes() -> tuple[str, ...]:
    """Every registered clip suffix."""
    return tuple(s for fmt in FORMATS for s in fmt.suffixes)


def kinds(labels: bool = False) -> str:
    """The supported kinds in words, e.g. '.bvh, or .amc with its .asf' (``labels``: as the help
    names them, e.g. 'CMU .amc')."""
    words = []
    for fmt in FORMATS:
        word = "/".join(fmt.suffixes) + (f" with its {fmt.companion.suffix}" if fmt.companion else "")
        words.append(f"{fmt.label} {word}" if labels and fmt.label else word)
    return ", or ".join(words)


# Imported after the bounds above, which the readers import from this package.
from . import asfamc, bvh  # noqa: E402

FORMATS: tuple[Format, ...] = (
    Format("bvh", (".bvh",), bvh.read, parents=bvh.read_parents),
    Format("asf/amc", (".amc",), asfamc.read, Companion(".asf", asfamc.default_asf_path),
           asfamc.read_parents, label="CMU"),
)
