"""Evaluation cases: a real take, a gap cut out of it, and the context kept on each side.

A gap is START:LENGTH in frames of the model rate (30 fps by default), or in seconds with an `s`
suffix (`10s:0.5s`). Model frame m is at time m / model_fps. The gap's LENGTH frames are N', the
frames the methods make; A ends on model frame START-1 and B starts on model frame START+LENGTH,
so at a 120 fps source the truth is the (LENGTH+1)*4 - 1 source frames strictly between them.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

from ..config import read_yaml
from ..errors import InputError
from ..transition.methods import NAMES as METHODS


@dataclass
class Case:
    name: str
    take: str                 # path of the take file
    gap_start: int            # model frames
    gap_length: int           # model frames (N')
    asf: str | None = None
    fps: float | None = None  # source frame rate override (AMC: default 120)


def _frames(text: str, model_fps: float, what: str) -> int:
    text = str(text).strip()
    try:
        if text.endswith("s"):
            seconds = float(text[:-1])
            if not math.isfinite(seconds):
                raise ValueError
            return int(round(seconds * model_fps))
        return int(text)
    except (ValueError, OverflowError):
        raise InputError(f"--gap {what} must be frames (e.g. 300) or seconds (e.g. 10s), got {text!r}") from None


def parse_gap(text: str, model_fps: float) -> tuple[int, int]:
    parts = str(text).split(":")
    if len(parts) != 2:
        raise InputError(f"--gap must be START:LENGTH, got {text!r}")
    start, length = _frames(parts[0], model_fps, "START"), _frames(parts[1], model_fps, "LENGTH")
    if start < 1:
        raise InputError(f"--gap START must be >= 1 (A needs at least one frame), got {start}")
    if length < 1:
        raise InputError(f"--gap LENGTH must be >= 1 frame, got {length}")
    return start, length


def parse_methods(text: str | None) -> tuple[str, ...]:
    if not text:
        return METHODS
    methods = tuple(m.strip() for m in text.split(",") if m.strip())
    unknown = [m for m in methods if m not in METHODS]
    if unknown or not methods:
        raise InputError(f"--methods: unknown method {unknown[0] if unknown else text!r} (known: {', '.join(METHODS)})")
    return methods


def load_suite(path: str, model_fps: float) -> dict:
    """{"cases": [Case], "methods": (...), "context": seconds | None} from a suite YAML file.

    Keys: `data_root` (folder the takes are relative to; itself relative to the suite file),
    `context` (seconds each side, optional), `methods` (optional list), `cases`: a list of
    {name, take, gap: "START:LENGTH", asf (optional), fps (optional)}.
    """
    spec = read_yaml(path, "suite")
    if not isinstance(spec, dict) or not isinstance(spec.get("cases"), list) or not spec["cases"]:
        raise InputError("a suite needs a non-empty 'cases' list", path)
    unknown = set(spec) - {"data_root", "context", "methods", "cases"}
    if unknown:
        raise InputError(f"unknown suite key '{sorted(unknown)[0]}'", path)
    if not isinstance(spec.get("data_root", "."), str):
        raise InputError("suite key 'data_root' must be a folder path", path)
    context = spec.get("context")
    if context is not None and not positive(context):
        raise InputError(f"suite key 'context' must be seconds > 0, got {context!r}", path)
    methods = suite_methods(spec, path)
    root = (Path(path).parent / spec.get("data_root", ".")).resolve()
    cases = []
    for k, item in enumerate(spec["cases"]):
        name = item_name(item, k, {c.name for c in cases}, "case", ("name", "take", "gap"), path)
        extra = set(item) - {"name", "take", "gap", "asf", "fps"}
        if extra:
            raise InputError(f"case '{name}': unknown key '{sorted(extra)[0]}'", path)
        for key in ("take", "gap", "asf"):
            if key in item and not isinstance(item[key], str):
                raise InputError(f"case '{name}': '{key}' must be a string", path)
        if item.get("fps") is not None and not positive(item["fps"]):
            raise InputError(f"case '{name}': 'fps' must be a number > 0", path)
        start, length = parse_gap(item["gap"], model_fps)
        asf = str(root / item["asf"]) if item.get("asf") else None
        cases.append(Case(name, str(root / item["take"]), start, length, asf, item.get("fps")))
    return {"cases": cases, "methods": methods, "context": context, "data_root": str(root)}


def suite_methods(spec: dict, path: str) -> tuple[str, ...]:
    """The suite's `methods` list, checked (default: every registered method)."""
    methods = spec.get("methods")
    if methods is not None and (not isinstance(methods, list) or not all(isinstance(m, str) for m in methods)):
        raise InputError("suite key 'methods' must be a list of method names", path)
    return parse_methods(",".join(methods)) if methods else METHODS


def item_name(item, k: int, taken: set, kind: str, required: tuple[str, ...], path: str) -> str:
    """The name of a suite's k-th case or pair, checked: the item is a mapping with the
    `required` keys, and its name (which names a folder under -o) is plain and unique."""
    if not isinstance(item, dict) or not set(required) <= set(item):
        raise InputError(f"{kind} {k + 1} needs {', '.join(required[:-1])} and {required[-1]}", path)
    name = item["name"]
    if not isinstance(name, str) or not SAFE_NAME.fullmatch(name) or name in taken:
        raise InputError(f"{kind} {k + 1}: name {name!r} must be unique and made of letters, digits, "
                         "'_', '-', '.', '@' (it names a folder)", path)
    return name


SAFE_NAME = re.compile(r"[A-Za-z0-9_@.-]+")


def positive(value) -> bool:
    """A finite number > 0 (not a bool)."""
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(float(value)) and value > 0)
