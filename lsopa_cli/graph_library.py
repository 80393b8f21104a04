"""`--library DIR`: more clips of A's skeleton for a long transition to draw segments from.

The clips are found as `lsopa pairs` finds them (library.library_clips), those whose skeleton
has A's topology kept (library.skeleton_signature). Their part of the motion graph (the clips
at the graph rate, each frame's feature and the jumps between the library's own frames, see
transition.motion_graph) is built once and cached as an HDF5 file with the artifacts'
provenance attributes and content checksum, named by a hash of the skeleton, the clips' SHA-256
and the graph's parameters: any changed clip or parameter makes a new one, and a damaged cache
file is rebuilt rather than used. The cache folder is $LSOPA_CACHE, else
$XDG_CACHE_HOME/lsopa, else ~/.cache/lsopa.

Each clip is measured on its own skeleton; played on A's, its root path is scaled by the two
figures' heights (a shorter subject's stride on a taller figure would skate).
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict
from pathlib import Path

import h5py
import numpy as np

from . import __version__
from .artifacts import _read_group, content_sha256, write_sealed
from .config import DEFAULTS
from .errors import InputError
from .fileio import sha256_file
from .library import library_clips, skeleton_signature
from .transition import motion_graph as mg

SCHEMA = "lsopa.library_graph"
SCHEMA_VERSION = 1


def cache_folder() -> Path:
    if os.environ.get("LSOPA_CACHE"):
        return Path(os.environ["LSOPA_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "lsopa"


def _key(signature, hashes, params) -> str:
    text = json.dumps({"skeleton": list(signature), "clips": hashes, "params": asdict(params),
                       "schema": SCHEMA_VERSION}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def _build(clips, params):
    """The library's groups: per clip its frames at the graph rate (root in cm), features,
    velocities and figure height; and the jumps within the library."""
    from .pipeline import read_motion     # the runner calls the stage functions (test_layout)

    groups, feats, vels, sizes = {}, [], [], []
    for i, path in enumerate(clips):
        m = read_motion(path, DEFAULTS)
        rot, root = mg._at_rate(m.rotations, m.root_positions, m.fps, params.graph_fps, from_end=False)
        f, v = mg.frame_features(m.skeleton, rot, root, params.graph_fps, params)
        groups[f"clip_{i:04d}"] = {"rotations": rot, "root_cm": root * m.skeleton.unit_cm, "features": f,
                                   "velocities": v, "height_cm": mg.figure_height_cm(m.skeleton),
                                   "path": Path(path).name}
        feats.append(f), vels.append(v), sizes.append(len(rot))
    clip_of = np.repeat(np.arange(len(sizes)), sizes)
    frame_of = np.concatenate([np.arange(s) for s in sizes])
    last_of = np.repeat(np.array(sizes) - 1, sizes)
    F = np.concatenate(feats)
    jv, jc = mg.find_jumps(F, clip_of, frame_of, last_of, params.graph_fps, np.arange(len(F)), params)
    groups["jumps"] = {"targets": jv, "costs": jc}
    return groups


def _read(path: Path):
    try:
        with h5py.File(path, "r") as fh:
            meta = {k: (v.item() if isinstance(v, np.generic) else v) for k, v in fh.attrs.items()}
            groups = {name: _read_group(fh[name]) for name in fh}
    except Exception:   # a damaged or foreign file: rebuild
        return None
    if meta.get("schema") != SCHEMA or meta.get("content_sha256") != content_sha256(meta, groups):
        return None
    return groups


def _write(path: Path, groups, inputs):
    meta = {"schema": SCHEMA, "schema_version": SCHEMA_VERSION, "tool_version": __version__,
            "inputs": json.dumps([{"path": p, "sha256": s} for p, s in inputs])}
    path.parent.mkdir(parents=True, exist_ok=True)
    write_sealed(path, meta, groups)


def library_graph(folder, skeleton, params: mg.GraphParams = mg.PARAMS, cache=None, warn=None):
    """(GraphClips for a gap of `skeleton`'s clips, cache file path, whether it was built now)."""
    sig = tuple(int(p) for p in skeleton.parents)
    clips = [c for c in library_clips(str(folder), warn) if skeleton_signature(c) == sig]
    if not clips:
        raise InputError("no clip of this skeleton in the --library folder", str(folder))
    hashes = [sha256_file(c) for c in clips]
    path = Path(cache or cache_folder()) / f"graph-{_key(sig, hashes, params)[:24]}.h5"
    groups = _read(path) if path.is_file() else None
    built = groups is None
    if built:
        groups = _build(clips, params)
        _write(path, groups, [(Path(c).name, h) for c, h in zip(clips, hashes)])
    height = mg.figure_height_cm(skeleton)
    out = mg.GraphClips()
    for name in sorted(k for k in groups if k.startswith("clip_")):
        g = groups[name]
        scale = height / float(g["height_cm"])
        out.rotations.append(g["rotations"])
        out.roots.append(g["root_cm"] * scale / skeleton.unit_cm)
        out.features.append(g["features"] * scale)
        v = g["velocities"].copy()
        v[:, [0, 1, 3]] *= scale
        out.velocities.append(v)
    out.jumps = (groups["jumps"]["targets"], groups["jumps"]["costs"])
    return out, path, built
