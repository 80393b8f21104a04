"""What every group of an artifact must hold, checked when an artifact is read and again when a
group is made into its stage data (the from_group of each class in stage_data).

A spec per key: ``"f[F,J,3,3]"`` a float array of that shape, all finite; ``"i[J]"`` an integer
array; ``"str"``, ``"int"``, ``"num+"`` (a finite number > 0), ``"num0"`` (a finite number
>= 0) an attribute. Letters are sizes that must agree within a group (a clip's J joints, F
frames); digits are fixed sizes. A key ending in ``?`` may be absent. Stage outputs are checked before any maths runs on them, so a
damaged or hollow artifact is named, not propagated.
"""

from __future__ import annotations

import re

import numpy as np

from .errors import InputError, quote
from .models.kernels import KERNEL_KEYS, KERNELS

CLIP = {
    "joint_names": "str", "channels": "str", "unit_cm": "num+", "fps": "num+",
    "parents": "i[J]", "offsets": "f[J,3]", "end_site_joints": "i[E]", "end_site_offsets": "f[E,3]",
    "rotations": "f[F,J,3,3]", "root_positions": "f[F,3]", "channel_values?": "f[F,C]",
}
GROUPS = {
    "clip": CLIP, "clip_a": CLIP, "clip_b": CLIP,
    "init": {"X0": "f[N,Q]", "Y": "f[N,D]", "raw": "f[N,R]", "starts": "i[2]", "model_fps": "num+",
             "spec": {"keep": "i[R]", "mean": "f[R]", "scale": "f[R]", "reference": "f[J,3,3]"}},
    # alpha [A] and beta [B]: as many as their kernels have parameters (_check_kernels).
    "model": {"X": "f[N,Q]", "Y": "f[N,D]", "alpha": "f[A]", "beta": "f[B]", "mean": "f[D]", "w": "f[D]",
              "starts": "i[S]", "dynamics_kernel?": "str", "observation_kernel?": "str", "inducing?": "int"},
}
TRANSITION = {
    "latents": {"latents": "f[T,Q]", "features": "f[T,D]", "variance": "f[T]"},
    "poses": {"rotations": "f[K,J,3,3]", "root_positions": "f[K,3]", "exit_frame?": "int", "entry_frame?": "int",
              "match_cost?": "num0", "end_cost?": "num0", "declined?": "int", "length_s?": "num+", "length_parts?": "f[3]"},
}
REFIT = {"X": "f[M,Q]", "Y": "f[M,D]", "alpha": "f[A]", "beta": "f[B]", "mean": "f[D]", "w": "f[D]",
         "n_a": "int", "n_transition": "int", "dynamics_kernel?": "str", "observation_kernel?": "str",
         "inducing?": "int"}

_ARRAY = re.compile(r"([fi])\[(.*)\]")


CLIPS = ("clip", "clip_a", "clip_b")


def check_groups(groups: dict, path: str) -> None:
    """InputError naming the first key of `groups` that is missing, of the wrong kind or shape,
    or not finite; the transition and refit groups are checked by their kind."""
    # Every group's keys before any clip's hierarchy, the clip and model groups first: of two
    # damaged groups, the one named is the one it always was.
    for name in [n for n in groups if n in GROUPS] + [n for n in ("transition", "refit") if n in groups]:
        _check_layout(name, groups[name], path)
    for name in CLIPS:
        if name in groups:
            _check_hierarchy(name, groups[name], path)


def check_group(name: str, content: dict, path: str | None = None) -> None:
    """One group as check_groups checks it in an artifact: `name` says which layout applies."""
    _check_layout(name, content, path)
    if name in CLIPS:
        _check_hierarchy(name, content, path)


def _check_layout(name: str, content: dict, path: str | None) -> None:
    if name == "model" and isinstance(content, dict) and content.get("skipped", 0):
        return   # a skipped fit (a method that uses no model) holds only its reason
    if name in GROUPS:
        _check(content, GROUPS[name], name, path, {})
        if name == "model":
            _check_kernels(content, name, path)
    elif name == "transition":
        kind = content.get("kind", "latents")
        if kind not in TRANSITION:
            raise InputError(f"damaged artifact: transition/kind is {quote(kind)}, not latents or poses", path)
        _check(content, TRANSITION[kind], "transition", path, {})
    elif name == "refit" and not content.get("skipped", 0):
        _check(content, REFIT, "refit", path, {})
        _check_kernels(content, "refit", path)


def _check_hierarchy(name: str, content: dict, path: str | None) -> None:
    parents = content["parents"]
    if parents[0] != -1 or np.any(parents[1:] < 0) or np.any(parents[1:] >= np.arange(1, len(parents))):
        raise InputError(f"damaged artifact: {name}/parents is not a hierarchy (root first, "
                         "parents before children)", path)


def _check_kernels(content: dict, where: str, path: str) -> None:
    """The model's kernels are registered and alpha / beta hold as many values as they have parameters."""
    # A model group names its kernels only when they are not the defaults.
    for key, (group, default) in KERNEL_KEYS.items():
        name = content.get(key, default)
        if name not in KERNELS:
            raise InputError(f"damaged artifact: {where}/{key} is {quote(name)}, not one of {', '.join(KERNELS)}", path)
        n = KERNELS[name].n_params
        if content[group].shape != (n,):
            raise InputError(f"damaged artifact: {where}/{group} has shape {list(content[group].shape)}, "
                             f"expected [{n}] (the {name} kernel's parameters)", path)


def _check(content: dict, spec: dict, where: str, path: str, sizes: dict) -> None:
    if not isinstance(content, dict):
        raise InputError(f"damaged artifact: {where} is not a group", path)
    for key, kind in spec.items():
        optional = key.endswith("?")
        key = key.rstrip("?")
        name = f"{where}/{key}"
        if key not in content:
            if optional:
                continue
            raise InputError(f"damaged artifact: no {name}", path)
        value = content[key]
        if isinstance(kind, dict):
            _check(value, kind, name, path, sizes)
            continue
        m = _ARRAY.fullmatch(kind)
        if m is None:
            _check_attribute(value, kind, name, path)
            continue
        if not isinstance(value, np.ndarray):
            raise InputError(f"damaged artifact: {name} is not an array", path)
        want_float = m.group(1) == "f"
        if (want_float and value.dtype.kind != "f") or (not want_float and value.dtype.kind not in "iu"):
            raise InputError(f"damaged artifact: {name} has dtype {value.dtype}, expected "
                             f"{'float' if want_float else 'integer'}", path)
        dims = m.group(2).split(",")
        if value.ndim != len(dims):
            raise InputError(f"damaged artifact: {name} has shape {list(value.shape)}, expected [{m.group(2)}]", path)
        for size, dim in zip(value.shape, dims):
            expected = int(dim) if dim.isdigit() else sizes.setdefault(dim, size)
            if size != expected:
                raise InputError(f"damaged artifact: {name} has shape {list(value.shape)}, expected "
                                 f"[{m.group(2)}] with {dim} = {expected}", path)
        if want_float and not np.all(np.isfinite(value)):
            raise InputError(f"damaged artifact: {name} holds NaN or infinite values", path)


def _check_attribute(value, kind: str, name: str, path: str) -> None:
    ok = {"str": isinstance(value, str),
          "int": isinstance(value, int) and not isinstance(value, bool),
          "num+": isinstance(value, (int, float)) and not isinstance(value, bool)
          and np.isfinite(value) and value > 0,
          "num0": isinstance(value, (int, float)) and not isinstance(value, bool)
          and np.isfinite(value) and value >= 0}[kind]
    if not ok:
        raise InputError(f"damaged artifact: {name} is {quote(value)}, expected {kind}", path)
