"""The stages as file-to-file steps (what each subcommand runs), and `blend`, which chains them.

Each step reads its input artifact(s), makes the groups its stage needs into stage data
(stage_data's from_group), runs the stage's pure function and writes its artifact atomically:
the input's groups as read, the stage's own output (to_group), its config section and its
inputs' hashes. `blend` runs exactly these steps through artifacts on disk, so it gives the
same bytes as running the stages by hand.
"""

from __future__ import annotations

import contextlib
import fcntl
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .artifacts import read_artifact, write_artifact
from .config import stage_config
from .errors import InputError, printable
from .stage_data import LatentTransition, from_artifact
from .stage_table import BY_NAME as STAGE
from .fileio import check_input, check_output, display_path, same_file, sha256_file
from .formats.bvh import write_bvh


def _say(message: str) -> None:
    print(printable(message), file=sys.stderr)    # names and paths from files: escaped


def progress_printer(stage: str, every: int = 25):
    """A fit progress callback printing every `every` iterations to stderr."""
    def report(iteration: int, objective: float) -> None:
        if iteration % every == 0:
            _say(f"{stage}: iteration {iteration:4d}  objective {objective:.6g}")
    return report


def _inputs(*paths) -> list[tuple[str, str]]:
    return [(display_path(p), sha256_file(p)) for p in paths]


def _check_output(out, *inputs) -> None:
    """Before any work: every input readable, the output writable and none of the inputs."""
    for p in inputs:
        check_input(p)
    check_output(out)
    for p in inputs:
        if same_file(out, p):
            raise InputError("output would overwrite an input", str(out))


def run_ingest(clip, out, config, asf=None, fps=None, frames=None, keep_tpose=None) -> None:
    _check_output(out, clip, *([asf] if asf else []))
    data, inputs = STAGE["ingest"].run(str(clip), config, asf=asf, fps=fps, frames=frames, keep_tpose=keep_tpose)
    write_artifact(out, "ingest", {"clip": data}, stage_config(config, "ingest"), inputs)


def run_init(clip_a, clip_b, out, config) -> None:
    _check_output(out, clip_a, clip_b)
    a = read_artifact(clip_a, "ingest", "init")
    b = read_artifact(clip_b, "ingest", "init")
    data = STAGE["init"].run(*from_artifact(a, "clip"), *from_artifact(b, "clip"), config,
                             warn=lambda msg: _say(f"warning: {msg}"))
    write_artifact(out, "init", {"clip_a": a["clip"], "clip_b": b["clip"], "init": data},
                   stage_config(config, "init"), _inputs(clip_a, clip_b))


def run_fit(init_file, out, config, quiet=False) -> None:
    _check_output(out, init_file)
    art = read_artifact(init_file, "init", "fit")
    model = STAGE["fit"].run(*from_artifact(art, "init"), config, progress=None if quiet else progress_printer("fit"))
    if not quiet:
        _say(f"fit: stopped after {model.n_iter} iterations ({model.stop_reason}), "
             f"objective {model.objective:.6g}")
    write_artifact(out, "fit", {**art.groups, "model": model}, stage_config(config, "fit"), _inputs(init_file))


# GP predictive variance above which a decoded pose is mostly the mean pose of the two windows
# rather than either clip's motion. It is in the pose-map kernel's own units: nothing known there
# is its prior k(x, x), which is 1 for the default rbf kernel (the threshold is set for that one).
VARIANCE_WARNING = 0.5


def run_solve(model_file, out, config) -> None:
    _check_output(out, model_file)
    art = read_artifact(model_file, "fit", "solve")
    trans = STAGE["solve"].run(*from_artifact(art, "clip_a", "clip_b", "init", "model"), config)
    variance = trans.variance if isinstance(trans, LatentTransition) else None
    if variance is not None and variance.max() > VARIANCE_WARNING:
        far = np.flatnonzero(variance > VARIANCE_WARNING) + 1
        _say(f"warning: the latent path leaves the data at transition frame(s) {_ranges(far)} of "
             f"{len(variance)} (GP variance up to {variance.max():.2f}; 1 = no data for the default rbf "
             f"pose-map kernel): those poses fall back toward the mean pose; a pose method (e.g. "
             f"--method continuation) avoids this")
    write_artifact(out, "solve", {**art.groups, "transition": trans}, stage_config(config, "solve"),
                   _inputs(model_file))


def _ranges(frames) -> str:
    """[1, 2, 3, 7] -> '1-3, 7'."""
    parts, start = [], None
    for i, f in enumerate(frames):
        if start is None:
            start = f
        if i + 1 == len(frames) or frames[i + 1] != f + 1:
            parts.append(f"{start}" if start == f else f"{start}-{f}")
            start = None
    return ", ".join(parts)


def run_refit(transition_file, out, config, quiet=False) -> None:
    _check_output(out, transition_file)
    art = read_artifact(transition_file, "solve", "refit")
    data = STAGE["refit"].run(*from_artifact(art, "model", "transition"), config,
                              progress=None if quiet else progress_printer("refit"))
    if not quiet and data.skipped:
        _say(f"refit: skipped ({data.reason})")
    elif not quiet:
        m = data.model
        _say(f"refit: stopped after {m.n_iter} iterations ({m.stop_reason}), objective {m.objective:.6g}")
    write_artifact(out, "refit", {**art.groups, "refit": data}, stage_config(config, "refit"),
                   _inputs(transition_file))


def run_export(refit_file, out, config, transition_only=False) -> dict:
    _check_output(out, refit_file)
    art = read_artifact(refit_file, "refit", "export")
    data = from_artifact(art, "clip_a", "clip_b", "init", "transition", "refit")
    skeleton, values, fps, counts = STAGE["export"].run(*data, transition_only=transition_only,
                                                        seam=config["export"]["seam"], feet=config["export"]["feet"])
    write_bvh(out, skeleton, values, fps, precision=int(config["export"]["precision"]))
    return counts


@dataclass(frozen=True)
class ClipInput:
    """One clip of a blend as the user gave it: its file, the skeleton file of a clip whose
    format has one (an .amc's .asf) and a frame rate overriding the file's."""
    path: str | Path
    asf: str | Path | None = None
    fps: float | None = None


def blend(clip_a: ClipInput | str | Path, clip_b: ClipInput | str | Path, out, config, keep_artifacts=None,
          keep_tpose=None, quiet=False) -> dict:
    """Run ingest -> init -> fit -> solve -> refit -> export; returns the frame counts. A clip
    given as a bare path is ClipInput(path)."""
    a, b = (c if isinstance(c, ClipInput) else ClipInput(c) for c in (clip_a, clip_b))
    _check_output(out, a.path, b.path, *[c.asf for c in (a, b) if c.asf])
    if keep_artifacts is not None:
        Path(keep_artifacts).mkdir(parents=True, exist_ok=True)
        with _only_user(Path(keep_artifacts)):
            return _blend_in(Path(keep_artifacts), a, b, out, config, keep_tpose, quiet)
    with tempfile.TemporaryDirectory(prefix="lsopa-") as tmp:
        return _blend_in(Path(tmp), a, b, out, config, keep_tpose, quiet)


@contextlib.contextmanager
def _only_user(folder: Path):
    """Hold an exclusive lock on `folder` for one blend: two blends writing the same a.h5,
    model.h5, ... into one --keep-artifacts folder at once would mix their pairs, so the second
    is refused with a clean error instead."""
    with open(folder / ".lsopa.lock", "a") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise InputError("another lsopa blend is using this --keep-artifacts folder; give each "
                             "blend its own folder", str(folder)) from None
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def _blend_in(d: Path, a: ClipInput, b: ClipInput, out, config, keep_tpose, quiet) -> dict:
    for clip, name in ((a, "a.h5"), (b, "b.h5")):
        run_ingest(clip.path, d / name, config, asf=clip.asf, fps=clip.fps, keep_tpose=keep_tpose)
    run_init(d / "a.h5", d / "b.h5", d / "init.h5", config)
    run_fit(d / "init.h5", d / "model.h5", config, quiet=quiet)
    run_solve(d / "model.h5", d / "transition.h5", config)
    run_refit(d / "transition.h5", d / "refit.h5", config, quiet=quiet)
    return run_export(d / "refit.h5", out, config)
