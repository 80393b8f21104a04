"""HDF5 artifacts passed between the stages.

An artifact is a tree of groups. Leaves are numpy arrays (datasets) or scalars / strings (group
attributes). The root attributes say what the file is::

    schema          "lsopa.<stage>"  (lsopa.clip, lsopa.init, lsopa.model, lsopa.transition, lsopa.refit)
    schema_version  1
    tool_version    lsopa version that wrote it
    stage_config    canonical JSON of the config sections the stage read; config_sha256 its hash
    inputs          JSON list of {"path", "sha256"} of the files the stage read
    content_sha256  checksum of all the above and every group (verified on read)

Each stage's step copies the groups of its input artifact as read and adds its own (the stage's
output, written by its to_group: see stage_data), so the last artifact holds everything `export`
needs (both clips, the features, both models, the transition).
Nothing run-specific (time, host) is written, so the same inputs and config give the same bytes.
"""

from __future__ import annotations

import hashlib
import json

import numpy as np

from . import __version__
from .config import canonical_json, config_sha256
from .artifact_layout import check_groups
from .artifact_values import check_meta, check_values
from .errors import InputError, printable, quote
from .fileio import atomic_path, check_input
from .limits import LIMITS
from .stage_table import STAGES


class _H5py:
    """h5py, imported on first use: a blend keeps its stages in memory and writes no artifact
    unless asked (--keep-artifacts), so it does not pay h5py's start-up (about 50 ms)."""

    def __getattr__(self, name):
        import h5py
        return getattr(h5py, name)


h5py = _H5py()

SCHEMA_VERSION = 2   # 2: a content checksum (content_sha256) over everything else
SCHEMAS = {s.name: s.schema for s in STAGES if s.schema}
# What each stage produces, for messages that tell the user which command makes what.
PRODUCED_BY = {schema: stage for stage, schema in SCHEMAS.items()}
# The groups each kind of artifact must hold.
REQUIRED_GROUPS = {s.schema: s.groups for s in STAGES if s.schema}


class Artifact:
    """An artifact read into memory: ``groups`` is a nested dict of arrays and attributes."""

    def __init__(self, path: str, schema: str, meta: dict, groups: dict):
        self.path = path
        self.schema = schema
        self.meta = meta
        self.groups = groups

    @property
    def stage(self) -> str:
        return PRODUCED_BY[self.schema]

    def __getitem__(self, name: str) -> dict:
        return self.groups[name]


def write_artifact(path, stage: str, groups: dict, stage_config: dict, inputs: list[tuple[str, str]]):
    """Write groups atomically (temporary file, then rename) with the provenance attributes. A
    group is a dict as read, or stage data (anything with to_group, see stage_data)."""
    groups = {name: g if isinstance(g, dict) else g.to_group() for name, g in groups.items()}
    meta = {"schema": SCHEMAS[stage], "schema_version": SCHEMA_VERSION, "tool_version": __version__,
            "stage_config": canonical_json(stage_config), "config_sha256": config_sha256(stage_config),
            "inputs": json.dumps([{"path": p, "sha256": s} for p, s in inputs])}
    write_sealed(path, meta, groups)


def write_sealed(path, meta: dict, groups: dict) -> None:
    """Write root attributes `meta` and group dicts atomically (temporary file, then rename),
    sealed with their content_sha256."""
    with atomic_path(path) as tmp, h5py.File(tmp, "w", track_order=False) as fh:
        for key, value in meta.items():
            fh.attrs[key] = value
        fh.attrs["content_sha256"] = content_sha256(meta, groups)
        for name in sorted(groups):
            _write_group(fh.create_group(name), groups[name])


def content_sha256(meta: dict, groups: dict) -> str:
    """Hex SHA-256 over an artifact's root attributes (``content_sha256`` itself aside) and every
    group, key by key in sorted order: arrays by dtype, shape and bytes, attributes by type and
    value as they read back. Stored at write, recomputed at read: damage is named, not used."""
    digest = hashlib.sha256()

    def feed(prefix: str, content: dict) -> None:
        # key=str: a damaged file can name a member in bytes, which must not stop the sort (the
        # checksum then fails, as it should); str keys sort exactly as before
        for key in sorted(content, key=str):
            value = content[key]
            name = f"{prefix}/{key}"
            if isinstance(value, dict):
                digest.update(f"{name}:group;".encode())
                feed(name, value)
            elif isinstance(value, np.ndarray):
                array = np.ascontiguousarray(value)
                digest.update(f"{name}:{array.dtype.str}{list(array.shape)};".encode())
                digest.update(array.tobytes())
            else:
                plain = _plain(np.asarray(value)[()])
                digest.update(f"{name}:{type(plain).__name__}={plain!r};".encode())

    feed("", {k: v for k, v in meta.items() if k != "content_sha256"})
    feed("", groups)
    return digest.hexdigest()


def _write_group(group: h5py.Group, content: dict) -> None:
    for key in sorted(content):
        value = content[key]
        if isinstance(value, dict):
            _write_group(group.create_group(key), value)
        elif isinstance(value, np.ndarray):
            group.create_dataset(key, data=value, track_times=False)
        elif isinstance(value, (str, bool, int, float, np.integer, np.floating)):
            group.attrs[key] = value
        else:
            raise TypeError(f"cannot store {key!r} of type {type(value).__name__} in an artifact")


def read_artifact(path, expected: str | tuple[str, ...], command: str) -> Artifact:
    """Read an artifact; the wrong kind, or not an artifact at all, is an InputError."""
    path = str(path)
    expected = (expected,) if isinstance(expected, str) else expected
    check_input(path, "artifact")      # a regular file: a FIFO would block h5py forever
    try:
        fh = h5py.File(path, "r")
    except FileNotFoundError:
        raise InputError("no such file", path) from None
    except OSError:
        raise InputError("not an HDF5 file (expected an lsopa artifact)", path) from None
    try:
        with fh:
            meta, groups = _read_all(fh, path, expected, command)
    except InputError:
        raise
    except Exception as e:   # h5py raises many kinds on a damaged file (OSError, KeyError, ...)
        raise InputError(f"damaged artifact: cannot read it ({e.__class__.__name__})", path) from None
    if meta.get("content_sha256") != content_sha256(meta, groups):
        raise InputError("damaged artifact: its content does not match its checksum (changed or "
                         "corrupted after lsopa wrote it); rerun the stage that made it", path)
    check_groups(groups, path)
    check_values(groups, path)
    check_meta(meta, PRODUCED_BY[meta["schema"]], groups, path)
    return Artifact(path, meta["schema"], meta, groups)


def _read_all(fh, path: str, expected: tuple[str, ...], command: str):
    schema = fh.attrs.get("schema")
    if isinstance(schema, bytes):
        schema = schema.decode("utf-8", "replace")
    if not isinstance(schema, str) or schema not in PRODUCED_BY:
        raise InputError("not an lsopa artifact (no 'schema' attribute)", path)
    version = fh.attrs.get("schema_version")
    if _plain(version) != SCHEMA_VERSION:
        raise InputError(f"artifact schema version {quote(_plain(version))} is not {SCHEMA_VERSION} (written by "
                         "another lsopa version?); rerun the stage that made it", path)
    if PRODUCED_BY[schema] not in expected:
        wanted = " or ".join(f"{SCHEMAS[s]} (from `lsopa {s}`)" for s in expected)
        raise InputError(
            f"this is a {schema} artifact (from `lsopa {PRODUCED_BY[schema]}`); "
            f"`lsopa {command}` needs {wanted}",
            path,
        )
    _survey(fh, path)
    missing = [g for g in REQUIRED_GROUPS[schema] if g not in fh]
    if missing:
        raise InputError(f"damaged {schema} artifact: no '{missing[0]}' group", path)
    meta = {k: _plain(v) for k, v in fh.attrs.items()}
    groups = {name: _read_group(fh[name]) for name in fh}
    return meta, groups


def _survey(fh: h5py.File, path: str) -> None:
    """Check the whole file's structure before a byte of data is read: only groups and
    datasets joined by hard links (an external or soft link could make lsopa read another
    file, or loop), no dataset stored outside the file or assembled from others (external
    storage can be a FIFO that blocks forever, or any file), numeric data only, scalar
    attributes, at most LIMITS.artifact_depth levels; and the bytes every dataset declares
    (what reading or decompressing it takes) within a budget set by the clips' own frame and
    joint counts (_budget)."""
    declared, clips = [], {}

    def walk(group: h5py.Group, prefix: str, depth: int) -> None:
        if depth > LIMITS.artifact_depth:
            raise InputError(f"damaged artifact: groups nested deeper than {LIMITS.artifact_depth} at "
                             f"{prefix or '/'}", path)
        _check_attributes(group, prefix or "/", path)
        for key in group:
            name = f"{prefix}/{key}"
            link = group.get(key, getlink=True)
            if not isinstance(link, h5py.HardLink):
                raise InputError(f"damaged artifact: {name} is a {type(link).__name__} (an lsopa artifact "
                                 "holds its data itself; links are not followed)", path)
            item = group.get(key)
            if isinstance(item, h5py.Group):
                walk(item, name, depth + 1)
                continue
            if not isinstance(item, h5py.Dataset):
                raise InputError(f"damaged artifact: {name} is not a group or a dataset", path)
            if item.external or item.is_virtual:
                raise InputError(f"damaged artifact: {name} is stored outside the file (external or "
                                 "virtual storage is not read)", path)
            if item.dtype.kind not in "fiub" or item.dtype.itemsize > 16:
                raise InputError(f"damaged artifact: {name} has dtype {item.dtype}, not numbers", path)
            _check_attributes(item, name, path)
            declared.append(int(np.prod(item.shape, dtype=object)) * item.dtype.itemsize)
            if key == "rotations" and prefix.lstrip("/") in ("clip", "clip_a", "clip_b") and item.ndim == 4:
                clips[prefix.lstrip("/")] = item.shape[:2]

    walk(fh, "", 0)
    budget = _budget(clips, path)
    if sum(declared) > budget:
        raise InputError(f"damaged artifact: its datasets declare {sum(declared):,} bytes, over the "
                         f"{budget:,} its clips' frames and joints allow", path)


def _budget(clips: dict, path: str) -> int:
    """LIMITS.artifact_factor times the clips' rotations (8-byte floats) plus a fixed slack; a
    clip longer than LIMITS.clip_frames is refused outright."""
    from .stages.ingest import MAX_JOINTS

    total = 0
    for name, (frames, joints) in clips.items():
        if frames > LIMITS.clip_frames or joints > MAX_JOINTS:
            raise InputError(f"damaged artifact: {name} declares {frames:,} frames of {joints:,} joints; lsopa "
                             f"handles at most {LIMITS.clip_frames:,} frames and {MAX_JOINTS} joints", path)
        total += frames * joints * 9 * 8
    return int(LIMITS.artifact_factor * total) + LIMITS.artifact_slack_bytes


def _check_attributes(obj, name: str, path: str) -> None:
    """Every attribute a scalar number or string (what write_artifact stores)."""
    for key in obj.attrs:
        aid = obj.attrs.get_id(key)
        kind = aid.dtype.kind
        string = h5py.check_string_dtype(aid.dtype) is not None or kind == "S"
        if aid.shape not in ((), None) or not (string or kind in "fiub"):
            raise InputError(f"damaged artifact: attribute {printable(key)} of {name} is not a scalar "
                             "number or text", path)


def _read_group(group: h5py.Group) -> dict:
    out = {k: _plain(v) for k, v in group.attrs.items()}
    for key, item in group.items():
        out[key] = _read_group(item) if isinstance(item, h5py.Group) else item[()]
    return out


def _plain(value):
    """h5py hands back numpy scalars; make them plain Python so JSON and comparisons work."""
    if isinstance(value, np.generic):
        return value.item()
    return value


def describe(path) -> str:
    """A human-readable listing of an artifact: schema, provenance, config, shapes."""
    art = read_artifact(path, tuple(SCHEMAS), "inspect")
    lines = [f"{path}: {art.schema} (from `lsopa {art.stage}`), schema version {art.meta['schema_version']}",
             f"  tool version: {art.meta['tool_version']}"]
    for item in json.loads(art.meta["inputs"]):
        lines.append(f"  input: {item['path']}  sha256 {item['sha256']}")
    lines.append(f"  config (sha256 {art.meta['config_sha256'][:12]}): {art.meta['stage_config']}")
    for name in ("model", "refit"):
        group = art.groups.get(name)
        if group is not None and group.get("skipped", 0):
            lines.append(f"  {name}: skipped ({group.get('reason', 'no reason recorded')})")

    def walk(content: dict, prefix: str):
        for key in sorted(content):
            value = content[key]
            if isinstance(value, dict):
                lines.append(f"  {prefix}{key}/")
                walk(value, prefix + "  ")
            elif isinstance(value, np.ndarray):
                lines.append(f"  {prefix}{key}: {value.dtype} {list(value.shape)}")
            else:
                text = str(value)
                lines.append(f"  {prefix}{key} = {text if len(text) <= 70 else text[:67] + '...'}")

    walk(art.groups, "")
    # Names, paths and attributes come from the file: escaped before they reach a terminal.
    return "\n".join(printable(line) for line in lines)
