"""Stage configuration: defaults, YAML loading and validation.

``configs/default.yaml`` documents every key (a test checks it equals ``DEFAULTS``). A user's YAML
file may set any subset of the keys; the rest keep their defaults. Each stage reads only its own
section(s) (``STAGE_SECTIONS``) and records exactly that in its artifact, so an edit to one
section reruns only the stages that read it.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from pathlib import Path

import yaml

from .errors import InputError, quote
from .fileio import read_bounded
from .limits import LIMITS
from .models.kernels import DEFAULT_DYNAMICS, DEFAULT_OBSERVATION, KERNEL_KEYS, KERNELS
from .stage_table import BY_NAME, STAGES

DEFAULTS: dict = {
    "ingest": {
        "keep_tpose": False,
    },
    "init": {
        "model_fps": 30.0,
        "context_a": 60,
        "context_b": 60,
        "q": 3,
    },
    "fit": {
        "lambda": 1.0,
        "dynamics_kernel": DEFAULT_DYNAMICS,
        "observation_kernel": DEFAULT_OBSERVATION,
        "alpha": list(KERNELS[DEFAULT_DYNAMICS].presets),
        "beta": list(KERNELS[DEFAULT_OBSERVATION].presets),
        "w": 1.0,
        "kappa": 1000.0,
        "bounds": {
            "alpha": [1e-3, 1e3],
            "beta": [1e-3, 1e3],
            "w": [1e-3, 1e3],
        },
        "kernels": "fixed",
        "max_iter": 3000,
        "gtol": 1e-3,
        "approximation": "exact",
        "inducing": 40,
    },
    "solve": {
        "frames": 15,
        "method": "continuation",
        "l": {"schedule": "sine", "peak": 2.0},
        "theta": {"schedule": "constant", "value": 45.0},
        "C": "auto",
        "seed": 0,
        "library": None,
        "search": None,
        "inertialization_s": None,
        "dead_blending_half_life_s": 0.1,
    },
    "refit": {
        "max_iter": 3000,
    },
    "export": {
        "seam": "velocity",
        "feet": True,
        "precision": 6,
    },
}

# The longest transition solve.frames may ask for: past 10 s a transition is no longer a move from
# A into B (blend in steps through an intermediate clip), and the lsopa method would take minutes.
MAX_TRANSITION_S = 10.0
MAX_SEARCH_S = 10.0       # the longest stretch of each clip solve.search may look through (seconds)


def _lsopa_estimate_s(n_frames: int) -> float:
    """A floor on the lsopa method's solve + refit time: 0.1 s per transition frame, measured at
    N' = 120 on a 2-core machine (it grows faster than linearly beyond)."""
    return 0.1 * n_frames


# Which config sections each stage reads, from the stage table (refit reuses the fit's kernel,
# priors and bounds).
STAGE_SECTIONS = {s.name: s.sections for s in STAGES}

KERNEL_MODES = ("fixed", "map")
APPROXIMATIONS = ("exact", "sparse", "auto")
SEAMS = ("velocity", "linear")


class _BoundedLoader(yaml.SafeLoader):
    """yaml.SafeLoader that refuses what no config needs and a hostile file uses: nesting deeper
    than LIMITS.yaml_depth (a 40 kB ``[[[[...`` would overflow Python's stack), aliases that
    expand to more than LIMITS.yaml_expanded_nodes nodes (a few hundred bytes of nested
    anchors reach 10^9 nodes and gigabytes) and a key given twice in one mapping (the last one
    would silently win)."""

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0
        self._expanded = 0
        self._sizes: dict[int, int] = {}

    def _refuse(self, problem: str, mark):
        raise yaml.constructor.ConstructorError(None, None, problem, mark)

    def _size(self, node) -> int:
        """Nodes under `node` with every alias expanded (memoised: linear in the document)."""
        size = self._sizes.get(id(node))
        if size is None:
            if isinstance(node, yaml.SequenceNode):
                size = 1 + sum(self._size(child) for child in node.value)
            elif isinstance(node, yaml.MappingNode):
                size = 1 + sum(self._size(k) + self._size(v) for k, v in node.value)
            else:
                size = 1
            self._sizes[id(node)] = size
        return size

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            anchored = self.anchors.get(event.anchor)
            if anchored is not None:
                self._expanded += self._size(anchored)
                if self._expanded > LIMITS.yaml_expanded_nodes:
                    self._refuse(f"aliases expand to more than {LIMITS.yaml_expanded_nodes:,} values "
                                 "(an alias bomb?)", event.start_mark)
            return super().compose_node(parent, index)
        self._depth += 1
        try:
            if self._depth > LIMITS.yaml_depth:
                self._refuse(f"nested more than {LIMITS.yaml_depth} levels deep", self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = set()
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue          # '<<' merges are meant to be overridden
                key = self.construct_object(key_node, deep=True)
                try:
                    duplicate = key in seen
                except TypeError:     # an unhashable key: PyYAML names it below
                    continue
                if duplicate:
                    self._refuse(f"key {quote(key)} is given twice in one mapping", key_node.start_mark)
                seen.add(key)
        return super().construct_mapping(node, deep=deep)


def read_yaml(path: str, what: str = "config"):
    """A YAML file's content, read by _BoundedLoader; a missing file, one that is not a regular
    file (a FIFO, /dev/zero) or over LIMITS.config_bytes, or a syntax error is an InputError
    with the line."""
    data = read_bounded(path, LIMITS.config_bytes, f"{what} file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(f"{what} file is not UTF-8 text", path) from None
    try:
        return yaml.load(text, Loader=_BoundedLoader)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(err, "problem", None) or "not valid YAML"
        raise InputError(f"invalid YAML: {problem}", path, line) from None
    except RecursionError:     # a backstop: the depth bound comes first
        raise InputError("invalid YAML: nested too deep", path) from None


def load_config(path: str | Path | None) -> dict:
    """The validated config: DEFAULTS overlaid with the YAML file (if any)."""
    config = copy.deepcopy(DEFAULTS)
    if path is None:
        return config
    path = str(path)
    user = read_yaml(path)
    if user is None:
        return config
    if not isinstance(user, dict):
        raise InputError("expected a mapping of sections (ingest, init, fit, ...) at top level", path)
    _merge(config, user, DEFAULTS, path, prefix="")
    _kernel_presets(config, user)
    validate(config, path)
    return config


def _kernel_presets(config: dict, user: dict) -> None:
    """A config that chooses a kernel but not its parameters starts that kernel from its own
    presets (the defaults are the default kernels' and would not fit another)."""
    fit = user.get("fit") if isinstance(user.get("fit"), dict) else {}
    for key, (group, _) in KERNEL_KEYS.items():
        name = config["fit"][key]
        if key in fit and group not in fit and isinstance(name, str) and name in KERNELS:
            config["fit"][group] = list(KERNELS[name].presets)


def _merge(into: dict, user: dict, schema: dict, path: str, prefix: str) -> None:
    for key, value in user.items():
        name = f"{prefix}{key}"
        if key not in schema:
            known = ", ".join(schema)
            raise InputError(f"unknown config key '{name}' (known here: {known})", path)
        default = schema[key]
        # l, theta and C accept several shapes; validate() checks them.
        if isinstance(default, dict) and name not in ("solve.l", "solve.theta"):
            if not isinstance(value, dict):
                raise InputError(f"config key '{name}' must be a mapping", path)
            _merge(into[key], value, default, path, prefix=name + ".")
        else:
            into[key] = value


def _number(config: dict, dotted: str, path: str | None, *, integer=False, positive=True, minimum=None):
    section, key = dotted.split(".", 1)
    value = config[section]
    for part in key.split("."):
        value = value[part]
    ok = isinstance(value, int) if integer else isinstance(value, (int, float))
    if isinstance(value, bool) or not ok or not _finite(value):
        kind = "an integer" if integer else "a number"
        raise InputError(f"config key '{dotted}' must be {kind}, got {quote(value)}", path)
    if positive and value <= 0:
        raise InputError(f"config key '{dotted}' must be > 0, got {quote(value)}", path)
    if minimum is not None and value < minimum:
        raise InputError(f"config key '{dotted}' must be >= {minimum}, got {quote(value)}", path)
    return value


def _finite(value) -> bool:
    try:
        return math.isfinite(value)
    except OverflowError:  # an integer too large for a float
        return False


def _vector(value, dotted: str, length: int | None, path: str | None, positive=False, why: str = ""):
    if not isinstance(value, list) or not all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and _finite(v) for v in value
    ):
        raise InputError(f"config key '{dotted}' must be a list of numbers, got {quote(value)}", path)
    if length is not None and len(value) != length:
        raise InputError(f"config key '{dotted}' must have {length} values{why}, got {len(value)}", path)
    if positive and any(v <= 0 for v in value):
        raise InputError(f"config key '{dotted}' values must be > 0, got {quote(value)}", path)
    return value


def validate(config: dict, path: str | None = None) -> None:
    """Check types, ranges and list lengths, section by section (SECTION_CHECKS); raise
    InputError naming the key."""
    for check in SECTION_CHECKS.values():
        check(config, path)


def _check_ingest(config: dict, path: str | None) -> None:
    if not isinstance(config["ingest"]["keep_tpose"], bool):
        raise InputError("config key 'ingest.keep_tpose' must be true or false", path)


def _check_init(config: dict, path: str | None) -> None:
    fps = _number(config, "init.model_fps", path)
    if fps > LIMITS.model_fps:
        raise InputError(f"config key 'init.model_fps' must be at most {LIMITS.model_fps:g} (fps; above the "
                         f"capture rate the model only interpolates), got {quote(fps)}", path)
    _number(config, "init.context_a", path, integer=True, minimum=3)
    _number(config, "init.context_b", path, integer=True, minimum=3)
    _number(config, "init.q", path, integer=True, minimum=1)


def _check_fit(config: dict, path: str | None) -> None:
    """Kernel names, their parameters' counts, bounds and (for MAP) presets within them."""
    fit = config["fit"]
    if fit["lambda"] != "balanced":
        if isinstance(fit["lambda"], str):
            raise InputError("config key 'fit.lambda' must be a number or 'balanced'", path)
        _number(config, "fit.lambda", path)
    # alpha and beta are the chosen kernels' parameters, so their lengths come from the kernels.
    for key, (group, _) in KERNEL_KEYS.items():
        name = fit[key]
        if not isinstance(name, str) or name not in KERNELS:
            raise InputError(f"config key 'fit.{key}' must be one of {', '.join(KERNELS)}, got {quote(name)}", path)
        _vector(fit[group], f"fit.{group}", KERNELS[name].n_params, path, positive=True,
                why=f" (the parameters of fit.{key} {name}: {', '.join(KERNELS[name].param_names)})")
    _number(config, "fit.w", path)
    _number(config, "fit.kappa", path)
    for group in ("alpha", "beta", "w"):
        lo_hi = _vector(fit["bounds"][group], f"fit.bounds.{group}", 2, path, positive=True)
        if lo_hi[0] >= lo_hi[1]:
            raise InputError(f"config key 'fit.bounds.{group}' must be [low, high] with low < high", path)
    if fit["kernels"] not in KERNEL_MODES:
        raise InputError(f"config key 'fit.kernels' must be one of {', '.join(KERNEL_MODES)}", path)
    for group in ("alpha", "beta"):
        lo, hi = fit["bounds"][group]
        if fit["kernels"] == "map" and not all(lo <= v <= hi for v in fit[group]):
            raise InputError(f"config key 'fit.{group}' must lie within fit.bounds.{group} {lo:g}..{hi:g}, "
                             f"got {quote(fit[group])}", path)
    lo, hi = fit["bounds"]["w"]
    if not lo <= fit["w"] <= hi:
        raise InputError(f"config key 'fit.w' must lie within fit.bounds.w {lo:g}..{hi:g}, got {quote(fit['w'])}", path)
    _number(config, "fit.max_iter", path, integer=True)
    _number(config, "fit.gtol", path)
    if fit["approximation"] not in APPROXIMATIONS:
        raise InputError(f"config key 'fit.approximation' must be one of {', '.join(APPROXIMATIONS)}, "
                         f"got {quote(fit['approximation'])}", path)
    # Two sequences of at least SPARSE.min_per_sequence inducing latents each.
    _number(config, "fit.inducing", path, integer=True, minimum=4)


def _check_refit(config: dict, path: str | None) -> None:
    _number(config, "refit.max_iter", path, integer=True, positive=False, minimum=0)


def _check_solve(config: dict, path: str | None) -> None:
    """N' (in seconds at init.model_fps), the method, the schedules and C (q values)."""
    solve = config["solve"]
    if solve["frames"] == "auto":
        n_frames = None
    else:
        if isinstance(solve["frames"], str):
            raise InputError(f"config key 'solve.frames' must be an integer or auto, got {quote(solve['frames'])}", path)
        n_frames = _number(config, "solve.frames", path, integer=True, positive=False, minimum=1)
        seconds = n_frames / float(config["init"]["model_fps"])
        if seconds > MAX_TRANSITION_S:
            limit = int(MAX_TRANSITION_S * float(config["init"]["model_fps"]))
            raise InputError(
                f"solve.frames = {n_frames} is {seconds:.1f} s at init.model_fps {config['init']['model_fps']:g}, above "
                f"the {MAX_TRANSITION_S:g} s limit ({limit} frames): a transition that long is no longer a move from "
                f"A into B, and the lsopa method would take at least {_lsopa_estimate_s(n_frames) / 60:.0f} min "
                f"(the pose methods a few seconds); blend in steps through an intermediate clip instead", path)
    from .transition.methods import NAMES as METHODS   # the registry: loaded when a config is checked

    if solve["method"] not in METHODS:
        raise InputError(f"config key 'solve.method' must be one of {', '.join(METHODS)}", path)
    _number(config, "solve.seed", path, integer=True, positive=False, minimum=0)
    if solve.get("library") is not None and not isinstance(solve["library"], str):
        raise InputError("config key 'solve.library' must be a folder of clips or null", path)
    for key in ("l", "theta"):
        if n_frames is None and isinstance(solve[key], list):
            raise InputError(f"config key 'solve.{key}' is a list of N' values, which solve.frames: auto does not "
                             f"know in advance; give a schedule ({{schedule: ...}}) or a fixed solve.frames", path)
        _schedule(solve[key], f"solve.{key}", 1 if n_frames is None else n_frames, path)
    for key in ("search", "inertialization_s"):
        if solve[key] is not None:
            value = _number(config, f"solve.{key}", path)
            if key == "search" and value > MAX_SEARCH_S:
                raise InputError(f"config key 'solve.search' must be at most {MAX_SEARCH_S:g} s, got {quote(value)}", path)
    _number(config, "solve.dead_blending_half_life_s", path)
    if solve["search"] is not None and _uses_model(solve["method"]):
        raise InputError(f"solve.search needs a pose method (the {solve['method']} method's model is fitted on the "
                         f"clips' uncut ends); choose e.g. --method continuation", path)
    if solve["C"] != "auto":
        _vector(solve["C"], "solve.C", config["init"]["q"], path)


def _check_export(config: dict, path: str | None) -> None:
    if config["export"]["seam"] not in SEAMS:
        raise InputError(f"config key 'export.seam' must be one of {', '.join(SEAMS)}", path)
    if not isinstance(config["export"]["feet"], bool):
        raise InputError("config key 'export.feet' must be true or false", path)
    precision = _number(config, "export.precision", path, integer=True, minimum=1)
    if precision > 10:
        raise InputError(f"config key 'export.precision' must be 1 to 10 decimals, got {precision}", path)


# One check per config section, in the order the stages run (a section's check may read another
# section it depends on, as solve reads init.model_fps and init.q).
SECTION_CHECKS = {"ingest": _check_ingest, "init": _check_init, "fit": _check_fit, "refit": _check_refit,
                  "solve": _check_solve, "export": _check_export}


def _schedule(value, dotted: str, n_frames: int, path: str | None) -> None:
    """solve.l / solve.theta, checked by the very functions that expand them at solve time
    (transition.schedules), so the config and the solver accept exactly the same schedules."""
    from .transition.schedules import expand_l, expand_theta

    try:
        (expand_theta if dotted.endswith("theta") else expand_l)(value, n_frames)
    except ValueError as e:
        raise InputError(f"config key '{dotted}': {e}", path) from None


def check_sections(sections: dict, context: dict | None = None, path: str | None = None) -> None:
    """Config sections as an artifact records them (stage_config): each a complete section that
    passes its check, with `context` ({section: {key: value}}) for the keys of other sections a
    check reads."""
    config = copy.deepcopy(DEFAULTS)
    for section, values in (context or {}).items():
        config[section].update(values)
    _merge(config, sections, DEFAULTS, path, prefix="")
    for name, values in sections.items():
        missing = sorted(set(DEFAULTS[name]) - set(values))
        if missing:
            raise InputError(f"config section '{name}' has no key '{missing[0]}'", path)
        SECTION_CHECKS[name](config, path)


def _uses_model(method: str) -> bool:
    from .transition.methods import uses_model

    return uses_model(method)


def with_frames(config: dict, frames: int | str | None) -> dict:
    """The config with solve.frames (N', or auto) overridden from the command line, revalidated."""
    if frames is None:
        return config
    config = copy.deepcopy(config)
    if frames != "auto" and (isinstance(frames, bool) or not isinstance(frames, int) or frames < 1):
        raise InputError(f"--frames must be an integer >= 1 (N' transition frames) or auto, got {quote(frames)}")
    config["solve"]["frames"] = frames
    validate(config, "--frames")
    return config


def with_options(config: dict, method: str | None = None, search: float | None = None) -> dict:
    """The config with solve.method and solve.search overridden from the command line, revalidated."""
    if method is None and search is None:
        return config
    config = copy.deepcopy(config)
    if method is not None:
        config["solve"]["method"] = method
    if search is not None:
        config["solve"]["search"] = search
    validate(config, "--search" if search is not None else "--method")
    return config


def stage_config(config: dict, stage: str) -> dict:
    """The part of the config a stage reads and records: {section: {...}} (stage_table's
    Stage.config: its sections, or what its view says)."""
    return BY_NAME[stage].config(config)


def canonical_json(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"))


def config_sha256(obj) -> str:
    return hashlib.sha256(canonical_json(obj).encode()).hexdigest()
