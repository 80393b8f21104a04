"""What an artifact's values must mean, beyond the shapes artifact_layout checks: a file edited
and resealed (its checksum recomputed) must be refused here, with one error naming the field,
rather than crash a stage or give a wrong BVH.

JSON fields parse and have their types; indices lie in range; rotation matrices are rotations
(orthonormal, determinant +1, to LIMITS.rotation_tolerance); coordinates stay within the bound
every number read from a clip file keeps (formats.MAX_VALUE); kernel parameters are positive.
"""

from __future__ import annotations

import json

import numpy as np

from .errors import InputError, quote
from .limits import LIMITS
from .skeleton import POSITION_CHANNELS, ROTATION_CHANNELS

CHANNEL_NAMES = frozenset(ROTATION_CHANNELS + POSITION_CHANNELS)
CLIPS = ("clip", "clip_a", "clip_b")


def _fail(message: str, path) -> None:
    raise InputError(f"damaged artifact: {message}", path)


def json_field(text, name: str, path, check) -> object:
    """The parsed JSON of attribute `name`; `check(value)` says whether its type is right."""
    try:
        value = json.loads(text) if isinstance(text, str) else None
    except (ValueError, RecursionError):
        value = None
    if value is None or not check(value):
        _fail(f"{name} is not the JSON it should be, got {quote(text)}", path)
    return value


def _strings(value) -> bool:
    return isinstance(value, list) and all(isinstance(v, str) for v in value)


def check_rotations(r: np.ndarray, name: str, path) -> None:
    """Every 3x3 matrix of `r` [..., 3, 3] orthonormal with determinant +1."""
    if r.size == 0:
        return
    m = r.reshape(-1, 3, 3)
    error = np.abs(np.einsum("nji,njk->nik", m, m) - np.eye(3)).max()
    if not error <= LIMITS.rotation_tolerance or np.linalg.det(m).min() <= 0:
        _fail(f"{name} holds matrices that are not rotations (orthonormality error {error:.3g}, "
              f"allowed {LIMITS.rotation_tolerance:g})", path)


def _bounded(a: np.ndarray, name: str, path) -> None:
    from .formats import MAX_VALUE

    if a.size and np.abs(a).max() > MAX_VALUE:
        _fail(f"{name} holds values beyond {MAX_VALUE:g}", path)


def _indices(a: np.ndarray, low: int, high: int, name: str, path, increasing: bool = True) -> None:
    """Integers of `a` in [low, high), strictly increasing if `increasing`."""
    if a.size and (a.min() < low or a.max() >= high or (increasing and np.any(np.diff(a) <= 0))):
        _fail(f"{name} holds {quote(a.tolist())}, expected {'increasing ' if increasing else ''}"
              f"indices in {low}..{high - 1}", path)


def check_clip(name: str, g: dict, path) -> None:
    n_joints = len(g["parents"])
    json_field(g["joint_names"], f"{name}/joint_names", path, lambda v: _strings(v) and len(v) == n_joints)
    channels = json_field(g["channels"], f"{name}/channels", path,
                          lambda v: isinstance(v, list) and len(v) == n_joints
                          and all(_strings(c) and set(c) <= CHANNEL_NAMES for c in v))
    _indices(g["end_site_joints"], 0, n_joints, f"{name}/end_site_joints", path)
    check_rotations(g["rotations"], f"{name}/rotations", path)
    for key in ("offsets", "end_site_offsets", "root_positions", "channel_values"):
        if key in g:
            _bounded(g[key], f"{name}/{key}", path)
    if "channel_values" in g and g["channel_values"].shape[1] != sum(len(c) for c in channels):
        _fail(f"{name}/channel_values has {g['channel_values'].shape[1]} columns, its channels "
              f"{sum(len(c) for c in channels)}", path)


def _positive(a: np.ndarray, name: str, path) -> None:
    if a.size and not np.all(a > 0):
        _fail(f"{name} must be > 0", path)


def check_model(name: str, g: dict, path, starts: bool = True) -> None:
    if g.get("skipped"):            # a pose method's model: no fit, nothing else to check
        return
    for key in ("alpha", "beta", "w"):
        _positive(g[key], f"{name}/{key}", path)
    if starts and "starts" in g:
        _indices(g["starts"], 0, len(g["X"]), f"{name}/starts", path)


def check_values(groups: dict, path) -> None:
    """The meaning of every group present (shapes already checked by artifact_layout)."""
    for name in CLIPS:
        if name in groups:
            check_clip(name, groups[name], path)
    if "init" in groups:
        g = groups["init"]
        _indices(g["starts"], 0, len(g["Y"]), "init/starts", path)
        keep = g["spec"]["keep"]
        if len(keep) != g["raw"].shape[1] or not np.isin(keep, (0, 1)).all() or int(keep.sum()) != g["Y"].shape[1]:
            _fail("init/spec/keep does not pick the features init/Y holds", path)
        check_rotations(g["spec"]["reference"], "init/spec/reference", path)
        if g["model_fps"] > LIMITS.model_fps:
            _fail(f"init/model_fps is {quote(g['model_fps'])}, above {LIMITS.model_fps:g}", path)
    if "model" in groups:
        check_model("model", groups["model"], path)
    t = groups.get("transition")
    if t is not None and t.get("kind", "latents") == "poses":
        check_rotations(t["rotations"], "transition/rotations", path)
        _bounded(t["root_positions"], "transition/root_positions", path)
        _check_cut(t, groups, path)
    r = groups.get("refit")
    if r is not None and not r.get("skipped", 0):
        check_model("refit", r, path, starts=False)
        m = len(r["X"])
        if not (0 <= r["n_a"] and r["n_transition"] >= 1 and r["n_a"] + r["n_transition"] <= m):
            _fail(f"refit/n_a {r['n_a']} and n_transition {r['n_transition']} do not fit its {m} frames", path)


def _frames_at(clip: dict, fps: float) -> int:
    """How many frames a clip group has played at `fps` (transition.search.at_rate's count)."""
    n, own = len(clip["rotations"]), float(clip["fps"])
    return n if abs(own - fps) < 1e-9 else int(np.floor((n - 1) / own * fps + 1e-9)) + 1


def _check_cut(t: dict, groups: dict, path) -> None:
    """solve.search's cut: both frames or neither, A's exit inside A, B's entry inside B (at A's
    rate), since export slices the clips there."""
    cut = [t.get("exit_frame"), t.get("entry_frame")]
    if cut == [None, None]:
        return
    if None in cut:
        _fail("transition has one of exit_frame and entry_frame without the other", path)
    if "clip_a" in groups and "clip_b" in groups:
        fps = float(groups["clip_a"]["fps"])
        for name, value, n in (("exit_frame", cut[0], len(groups["clip_a"]["rotations"])),
                               ("entry_frame", cut[1], _frames_at(groups["clip_b"], fps))):
            if not 0 <= value < n:
                _fail(f"transition/{name} is {quote(value)}, outside the clip's {n} frames", path)
    if t.get("declined") is not None and t["declined"] < 0:
        _fail(f"transition/declined is {quote(t['declined'])}, a count of cuts must be >= 0", path)
    parts = t.get("length_parts")
    if parts is not None and (np.asarray(parts) < 0).any():
        _fail("transition/length_parts holds a negative time", path)


def stage_group(stage: str) -> str:
    """The group a stage writes ('fit' writes 'model')."""
    return "model" if stage == "fit" else stage


def _recorded_sections(stage: str, recorded: dict) -> tuple[str, ...]:
    """The sections a stage's artifact records: all it may read, but solve records export's
    only when it searched (stage_table's solve view)."""
    from .config import STAGE_SECTIONS

    if stage == "solve" and (recorded.get("solve") or {}).get("search") is None:
        return ("solve",)
    return STAGE_SECTIONS[stage]


def check_meta(meta: dict, stage: str, groups: dict, path) -> None:
    """The root attributes: `inputs` a JSON list of {path, sha256}; `stage_config` a JSON
    mapping of exactly the sections `stage` reads, each valid (config.validate), hashed as
    config_sha256 says."""
    from .config import check_sections, config_sha256

    json_field(meta.get("inputs"), "inputs", path,
               lambda v: isinstance(v, list) and all(isinstance(i, dict) and isinstance(i.get("path"), str)
                                                     and isinstance(i.get("sha256"), str) for i in v))
    if not isinstance(meta.get("tool_version"), str):
        _fail(f"tool_version is {quote(meta.get('tool_version'))}, expected text", path)
    model = groups.get(stage_group(stage)) if stage == "fit" else None
    if model is not None and model.get("skipped"):
        # A skipped fit records only the pose method that made it skip (stage_table's fit view).
        from .transition.methods import TABLE, uses_model
        cfg = json_field(meta.get("stage_config"), "stage_config", path,
                         lambda v: isinstance(v, dict) and list(v) == ["solve"] and isinstance(v["solve"], dict)
                         and list(v["solve"]) == ["method"] and v["solve"]["method"] in TABLE
                         and not uses_model(v["solve"]["method"]))
        if meta.get("config_sha256") != config_sha256(cfg):
            _fail("stage_config does not match its config_sha256", path)
        return
    cfg = json_field(meta.get("stage_config"), "stage_config", path,
                     lambda v: isinstance(v, dict) and sorted(v) == sorted(_recorded_sections(stage, v)))
    if meta.get("config_sha256") != config_sha256(cfg):
        _fail("stage_config does not match its config_sha256", path)
    # The sections a check reads besides its own (solve reads init.q and init.model_fps) are
    # the ones this artifact's own init group was made with.
    context = {}
    if "init" in groups:
        context = {"init": {"q": int(groups["init"]["X0"].shape[1]), "model_fps": groups["init"]["model_fps"]}}
    try:
        check_sections(cfg, context)
    except InputError as err:
        raise InputError(f"damaged artifact: its stage_config: {err.message}", path) from None
