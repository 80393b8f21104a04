"""The runner: the one place the stage functions (stage_table) are called, each given its inputs'
stage data and only the part of the config it reads (Stage.config).

Two ways through the same chain, ingest -> init -> fit -> solve -> refit -> export:

* file to file (``run_ingest`` ... ``run_export``, what each subcommand runs; ``run_pair``,
  what `lsopa chain` runs for a pair; ``run_part``, a batch part's pairs one after another):
  each step reads its input artifact(s), makes the groups its stage needs into stage data
  (stage_data's from_group), runs the stage and writes its artifact atomically: the input's
  groups as read, the stage's own output (to_group), the config it read and its inputs' hashes;
* in memory (``Chain``: `blend`, `evaluate` and `plot`): each stage's output is handed on as it
  would be read back from its artifact (``_as_read``), so the frames are the ones the file
  steps make, to the bit. A Chain runs each stage once per config it reads, so the variants of
  one pair (methods, transition lengths) share what does not depend on them.

export makes the frames (stages.export.Frames); only ``run_export`` and ``blend`` write them.
"""

from __future__ import annotations

import contextlib
import copy
import fcntl
import json
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .artifacts import read_artifact, write_artifact
from .config import canonical_json, config_sha256
from .errors import ClipOptions, InputError, printable
from .stage_data import GROUP_TYPES, Clip, LatentTransition, from_artifact
from .transition.report import report_lines
from .stage_table import BY_NAME as STAGE
from .fileio import (atomic_path, atomic_write, check_input, check_output, display_path, read_bounded, same_file, sha256_file,
                     write_json)
from .formats.bvh import write_bvh


def _say(message: str) -> None:
    print(printable(message), file=sys.stderr)    # names and paths from files: escaped


def _warn(message: str) -> None:
    _say(f"warning: {message}")


def load_stage(name: str) -> None:
    """Import stage `name`'s module (and all it imports) now, so a caller that times the stage
    times its work, not the imports (the stage table imports a stage's function on first use)."""
    STAGE[name].function  # noqa: B018  (reading it is the import)


def run_stage(name: str, *inputs, config: dict, **options):
    """Stage `name` on its inputs' stage data, given only the part of `config` it reads."""
    stage = STAGE[name]
    return stage.function(*inputs, stage.config(config), **options)


def read_motion(path, config: dict):
    """A clip file's motion as ingest makes it (the motion graph library reads its clips so)."""
    return run_stage("ingest", str(path), config=config)[0].motion


def progress_printer(stage: str, every: int = 25):
    """A fit progress callback printing every `every` iterations to stderr."""
    def report(iteration: int, objective: float) -> None:
        if iteration % every == 0:
            _say(f"{stage}: iteration {iteration:4d}  objective {objective:.6g}")
    return report


def _report_fit(stage: str, model) -> None:
    if model.skipped:
        _say(f"{stage}: skipped ({model.reason})")
    else:
        _say(f"{stage}: stopped after {model.n_iter} iterations ({model.stop_reason}), objective {model.objective:.6g}")


# GP predictive variance above which a decoded pose is mostly the mean pose of the two windows
# rather than either clip's motion. It is in the pose-map kernel's own units: nothing known there
# is its prior k(x, x), which is 1 for the default rbf kernel (the threshold is set for that one).
VARIANCE_WARNING = 0.5


def _check_variance(trans) -> None:
    variance = trans.variance if isinstance(trans, LatentTransition) else None
    if variance is not None and variance.max() > VARIANCE_WARNING:
        far = np.flatnonzero(variance > VARIANCE_WARNING) + 1
        _say(f"warning: the latent path leaves the data at transition frame(s) {_ranges(far)} of "
             f"{len(variance)} (GP variance up to {variance.max():.2f}; 1 = no data for the default rbf "
             f"pose-map kernel): those poses fall back toward the mean pose; a pose method (e.g. "
             f"--method continuation) avoids this")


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


# --- file to file --------------------------------------------------------------------------------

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


def _write(out, stage: str, groups: dict, config: dict, inputs) -> None:
    write_artifact(out, stage, groups, STAGE[stage].config(config), inputs)


def run_ingest(clip, out, config, asf=None, fps=None, frames=None, keep_tpose=None,
               options: ClipOptions = ClipOptions()) -> None:
    _check_output(out, clip, *([asf] if asf else []))
    data, inputs = run_stage("ingest", str(clip), config=config, asf=asf, fps=fps, frames=frames, options=options,
                             keep_tpose=keep_tpose)
    _write(out, "ingest", {"clip": data}, config, inputs)


def run_init(clip_a, clip_b, out, config) -> None:
    _check_output(out, clip_a, clip_b)
    a = read_artifact(clip_a, "ingest", "init")
    b = read_artifact(clip_b, "ingest", "init")
    data = run_stage("init", *from_artifact(a, "clip"), *from_artifact(b, "clip"), config=config, warn=_warn)
    _write(out, "init", {"clip_a": a["clip"], "clip_b": b["clip"], "init": data}, config, _inputs(clip_a, clip_b))


def run_fit(init_file, out, config, quiet=False) -> None:
    _check_output(out, init_file)
    art = read_artifact(init_file, "init", "fit")
    model = run_stage("fit", *from_artifact(art, "init"), config=config,
                      progress=None if quiet else progress_printer("fit"))
    if not quiet:
        _report_fit("fit", model)
    _write(out, "fit", {**art.groups, "model": model}, config, _inputs(init_file))


def run_solve(model_file, out, config) -> None:
    _check_output(out, model_file)
    art = read_artifact(model_file, "fit", "solve")
    trans = run_stage("solve", *from_artifact(art, "clip_a", "clip_b", "init", "model"), config=config)
    for line in report_lines(trans, config):
        _say(line)
    _check_variance(trans)
    _write(out, "solve", {**art.groups, "transition": trans}, config, _inputs(model_file))


def run_refit(transition_file, out, config, quiet=False) -> None:
    _check_output(out, transition_file)
    art = read_artifact(transition_file, "solve", "refit")
    data = run_stage("refit", *from_artifact(art, "model", "transition"), config=config,
                     progress=None if quiet else progress_printer("refit"))
    if not quiet:
        _report_fit("refit", data.model if not data.skipped else data)
    _write(out, "refit", {**art.groups, "refit": data}, config, _inputs(transition_file))


def _check_legs(frames, config) -> None:
    """A skeleton without legs has no feet to finish: say so (its joint range and root are
    still finished)."""
    from .body import legs
    if config["export"]["feet"] and not legs(frames.skeleton):
        _warn("the skeleton has no legs (no hip-knee-ankle chain in its hierarchy): the transition's "
              "feet are not finished (its joint range and root height are)")


def run_export(refit_file, out, config, transition_only=False) -> dict:
    _check_output(out, refit_file)
    art = read_artifact(refit_file, "refit", "export")
    frames = run_stage("export", *from_artifact(art, *STAGE["export"].inputs), config=config)
    _check_legs(frames, config)
    return write_frames(out, frames, config, transition_only)


def write_frames(out, frames, config, transition_only=False) -> dict:
    """Write export's frames as a BVH (export.precision decimals); the frame counts written."""
    write_bvh(out, frames.skeleton, frames.channel_values(transition_only), frames.fps,
              precision=int(config["export"]["precision"]))
    counts = frames.counts
    return {"a": 0, "transition": counts["transition"], "b": 0} if transition_only else counts


# A pair's artifacts in its folder, and the stage that makes each from the one before.
PAIR_FILES = (("init", "init.h5"), ("fit", "model.h5"), ("solve", "transition.h5"), ("refit", "refit.h5"))


def run_pair(clip_a, clip_b, folder, out, config, time_files=False, record=False) -> dict:
    """init -> export of two clip artifacts in one process, as the stage commands run them one
    by one: init.h5, model.h5, transition.h5 and refit.h5 in `folder`, then the BVH `out`. An
    artifact already there that records the config its stage reads now and the hashes of its
    inputs as they are now is kept (its modification time renewed, so make sees it current) and
    not remade, so a stage runs only if its config or something before it changed. With
    `time_files`, each stage that ran writes its wall time to <file>.time (as --time-file).
    With `record`, the pair's record (RECORD, what pair_current reads) is written before the
    BVH takes its name, so the pair counts as done exactly when its BVH is in place."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    previous = (clip_a, clip_b)
    for stage, name in PAIR_FILES:
        target = folder / name
        t0 = time.perf_counter()
        if _current(target, stage, config, previous):
            os.utime(target)
        else:
            if stage == "init":
                run_init(clip_a, clip_b, target, config)
            else:
                {"fit": run_fit, "solve": run_solve, "refit": run_refit}[stage](
                    previous[0], target, config, **({} if stage == "solve" else {"quiet": True}))
            if time_files:
                _time_file(target, t0)
        previous = (target,)
    t0 = time.perf_counter()
    if not record:
        counts = run_export(previous[0], out, config)
        if time_files:
            _time_file(out, t0)
        return counts
    # The BVH is staged next to its place and renamed there only after the record is written,
    # so a pair is current exactly when its BVH exists (a killed run's stage file is swept by
    # the next write, fileio.atomic_path).
    out = Path(out)
    with atomic_path(out, suffix=".staged") as staged:
        counts = run_export(previous[0], staged, config)
        if time_files:
            _time_file(out, t0)
        files = _pair_files(clip_a, clip_b, folder, out, time_files)
        stats = _stats(files, {str(out): Path(staged)})   # a rename keeps inode, size and mtime
        write_json(folder / RECORD, {"config": _pair_config(config), "files": stats})
    return counts


# A pair's record in its folder: the hash of the config its stages read and, of every file its
# chain read or wrote (_pair_files, in that order), the inode, size and modification time when
# it finished.
RECORD = "chain.json"
RECORD_BYTES = 1 << 20     # a record is under a kilobyte; anything this big is not one


def _pair_config(config: dict) -> str:
    stages = (*(s for s, _ in PAIR_FILES), "export")
    return config_sha256({stage: canonical_json(STAGE[stage].config(config)) for stage in stages})


def _pair_files(clip_a, clip_b, folder: Path, out, time_files: bool) -> list[str]:
    made = [folder / name for _, name in PAIR_FILES] + [Path(out)]
    return [str(p) for p in (Path(clip_a), Path(clip_b), *made)] + ([f"{p}.time" for p in made] if time_files else [])


def _stats(files, instead: dict | None = None) -> list | None:
    """[inode, size, mtime_ns] of each file (a file of `instead` stat'ed at the path it maps
    to), or None if one is missing."""
    stats = []
    for f in files:
        try:
            st = os.stat((instead or {}).get(f, f))
        except OSError:
            return None
        stats.append([st.st_ino, st.st_size, st.st_mtime_ns])
    return stats


def pair_current(clip_a, clip_b, folder, out, config_hash: str, time_files: bool = False) -> bool:
    """Whether a pair is what run_pair would leave now, judged from its record alone (no
    artifact read, no hash): the config its stages read is the one recorded, and every file it
    read or wrote has the inode, size and modification time recorded (as make judges a file by
    its time; a clip artifact made again, a stage file replaced or deleted all change them).
    `config_hash` is _pair_config of the config (computed once for many pairs: it costs more
    than the check). False sends the pair through run_pair, which checks each stage by content."""
    folder = Path(folder)
    try:
        record = json.loads(read_bounded(folder / RECORD, RECORD_BYTES, "pair record"))
    except (InputError, ValueError):
        return False
    return (isinstance(record, dict) and record.get("config") == config_hash
            and record.get("files") == _stats(_pair_files(clip_a, clip_b, folder, out, time_files)))


def run_part(part_file, build, out, config: dict, time_files: bool = False) -> dict:
    """Every pair of a part file (batch.write_parts) through run_pair, one after the other in
    this process: the clip artifacts BUILD/clips/<key>.h5, the pair's folder BUILD/pairs/<NAME>,
    its BVH OUT/<NAME>.bvh. A pair that is current (pair_current) is kept without a look at
    its artifacts. A pair that fails with an InputError is named and the others still run;
    then one InputError says how many failed. Returns {"pairs", "ran", "kept"}."""
    from .batch import PAIR_SEPARATOR, read_part

    build, out = Path(build), Path(out)
    pairs = read_part(part_file)
    out.mkdir(parents=True, exist_ok=True)
    config_hash = _pair_config(config)
    ran = kept = 0
    failed = []
    for a, b, name in pairs:
        clips = [build / "clips" / f"{key}.h5" for key in name.split(PAIR_SEPARATOR)]
        folder, bvh = build / "pairs" / name, out / f"{name}.bvh"
        if pair_current(*clips, folder, bvh, config_hash, time_files):
            kept += 1
            continue
        _say(f"pair {a} {b}:")
        try:
            run_pair(*clips, folder, bvh, config, time_files=time_files, record=True)
        except InputError as err:
            _say(f"error: pair {a} {b}: {err}")
            failed.append(name)
            continue
        ran += 1
    if failed:
        raise InputError(f"{len(failed)} of the part's {len(pairs)} pairs failed (named above); the others "
                         "are done and kept by the next run", display_path(part_file))
    return {"pairs": len(pairs), "ran": ran, "kept": kept}


def _current(target: Path, stage: str, config: dict, inputs) -> bool:
    """Whether artifact `target` is what `stage` would write now: the config the stage reads and
    the hashes of `inputs` are the ones it records."""
    if not target.is_file():
        return False
    try:
        meta = read_artifact(target, stage, stage).meta
    except InputError:
        return False          # damaged or of another kind: remade
    recorded = [item["sha256"] for item in json.loads(meta["inputs"])]
    return (meta["stage_config"] == canonical_json(STAGE[stage].config(config))
            and recorded == [sha256_file(p) for p in inputs])


def _time_file(path, t0: float) -> None:
    with atomic_write(f"{path}.time") as fh:
        fh.write(f"{time.perf_counter() - t0:.3f}\n")


# --- in memory -----------------------------------------------------------------------------------

@dataclass(frozen=True)
class ClipInput:
    """One clip of a blend as the user gave it: its file, the skeleton file of a clip whose
    format has one (an .amc's .asf) and a frame rate overriding the file's."""
    path: str | Path
    asf: str | Path | None = None
    fps: float | None = None


def _copied(group: dict) -> dict:
    """A group with every array a fresh C-ordered copy, as h5py hands arrays back."""
    return {k: _copied(v) if isinstance(v, dict) else np.array(v, order="C") if isinstance(v, np.ndarray) else v
            for k, v in group.items()}


def _as_read(data, name: str):
    """Stage data as it would be read back from its artifact: the same values laid out the same
    in memory (BLAS rounds arrays fresh from the maths and arrays read from HDF5 differently in
    the last bit, and an artifact's reader sees the latter)."""
    return GROUP_TYPES[name].from_group(_copied(data.to_group()), None, name)


class Chain:
    """One pair's stages in memory. ``run(config)`` gives every stage's output for that config:
    {"clip_a", "clip_b", "init", "model", "transition", "refit", "frames"}. A stage already run
    with the same config (the part it reads) and the same inputs is not run again.

    A clip is a ClipInput (ingested here, with `keep_tpose`) or a Clip already made (the gap
    filling test cuts A and B from one take). place_b=False keeps B where it is (gap filling:
    its placement is the truth) instead of placing it by the root rule (a blend). `options`: what
    the calling command names each clip's options, for the hints (default: blend's)."""

    def __init__(self, clip_a: ClipInput | Clip, clip_b: ClipInput | Clip, place_b: bool = True,
                 keep_tpose: bool | None = None, quiet: bool = True, warn=_warn,
                 options: tuple[ClipOptions, ClipOptions] | None = None):
        self.clips = (clip_a, clip_b)
        self.options = options or (ClipOptions.of_clip("a"), ClipOptions.of_clip("b"))
        self.place_b, self.keep_tpose, self.quiet, self.warn = place_b, keep_tpose, quiet, warn
        self._done: dict = {}

    def _once(self, key, make):
        if key not in self._done:
            self._done[key] = make()
        return self._done[key]

    def _clip(self, clip, config: dict, options: ClipOptions) -> Clip:
        if isinstance(clip, Clip):
            return clip
        view = canonical_json(STAGE["ingest"].config(config))
        return self._once(("ingest", clip, view), lambda: _as_read(run_stage(
            "ingest", str(clip.path), config=config, asf=clip.asf, fps=clip.fps, keep_tpose=self.keep_tpose,
            warn=self.warn, options=options)[0], "clip"))

    def run(self, config: dict, until: str = "export") -> dict:
        data = {"clip_a": self._clip(self.clips[0], config, self.options[0]),
                "clip_b": self._clip(self.clips[1], config, self.options[1])}
        ingested = canonical_json(STAGE["ingest"].config(config))
        keys = {"clip_a": ("clip_a", ingested), "clip_b": ("clip_b", ingested)}
        options = {"init": {"warn": self.warn},
                   "fit": {"progress": None if self.quiet else progress_printer("fit")},
                   "solve": {"place_b": self.place_b},
                   "refit": {"progress": None if self.quiet else progress_printer("refit")},
                   "export": {"place_b": self.place_b}}
        for name in ("init", "fit", "solve", "refit", "export"):
            stage = STAGE[name]
            key = (name, canonical_json(stage.config(config)), tuple(keys[i] for i in stage.inputs))

            def make(stage=stage, name=name):
                out = run_stage(name, *(data[i] for i in stage.inputs), config=config, **options[name])
                self._announce(name, out, config)
                return out if name == "export" else _as_read(out, stage.output)

            data[stage.output], keys[stage.output] = self._once(key, make), key
            if name == until:
                break
        return data

    def _announce(self, name: str, out, config: dict) -> None:
        """What the file steps print for a stage (fit results, the variance warning)."""
        if name == "solve":
            if not self.quiet:
                for line in report_lines(out, config):
                    _say(line)
            _check_variance(out)
        elif name == "export":
            _check_legs(out, config)
        elif name in ("fit", "refit") and not self.quiet:
            _report_fit(name, out.model if name == "refit" and not out.skipped else out)


# --- blend ---------------------------------------------------------------------------------------

def blend(clip_a: ClipInput | str | Path, clip_b: ClipInput | str | Path, out, config, keep_artifacts=None,
          keep_tpose=None, quiet=False) -> dict:
    """Run ingest -> init -> fit -> solve -> refit -> export and write the BVH; returns the frame
    counts. A clip given as a bare path is ClipInput(path). With keep_artifacts the chain runs
    through the stage artifacts in that folder (the file steps); without, in memory (the same
    frames, no files)."""
    a, b = (c if isinstance(c, ClipInput) else ClipInput(c) for c in (clip_a, clip_b))
    _check_output(out, a.path, b.path, *[c.asf for c in (a, b) if c.asf])
    if keep_artifacts is not None:
        Path(keep_artifacts).mkdir(parents=True, exist_ok=True)
        with _only_user(Path(keep_artifacts)):
            return _blend_in(Path(keep_artifacts), a, b, out, config, keep_tpose, quiet)
    frames = Chain(a, b, keep_tpose=keep_tpose, quiet=quiet).run(config)["frames"]
    return write_frames(out, frames, config)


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
    for clip, which in ((a, "a"), (b, "b")):
        run_ingest(clip.path, d / f"{which}.h5", config, asf=clip.asf, fps=clip.fps, keep_tpose=keep_tpose,
                   options=ClipOptions.of_clip(which))
    run_init(d / "a.h5", d / "b.h5", d / "init.h5", config)
    run_fit(d / "init.h5", d / "model.h5", config, quiet=quiet)
    run_solve(d / "model.h5", d / "transition.h5", config)
    run_refit(d / "transition.h5", d / "refit.h5", config, quiet=quiet)
    return run_export(d / "refit.h5", out, config)


def with_method(config: dict, method: str, frames: int | None = None) -> dict:
    """A copy of `config` with solve.method (and solve.frames, when given) set."""
    cfg = copy.deepcopy(config)
    cfg["solve"]["method"] = method
    if frames is not None:
        cfg["solve"]["frames"] = frames
    return cfg
