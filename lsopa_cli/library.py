"""A motion library's transitions: the pairs file of a folder of clips, and the transition table.

`lsopa pairs DIR` lists the clips of a folder (the files of every format registered in
:mod:`lsopa_cli.formats`; an ``.amc`` only if its ASF is where ingest finds it) and writes the
pairs to blend: all ordered pairs of clips that share a skeleton (``--all``), one clip into
every clip of a folder (``--from A --to DIR2``), or all pairs within one CMU subject
(``--within 05``). The pairs file is what `make batch` and the Snakemake workflow read.

`lsopa table PAIRS` reads what a batch run left (the stage artifacts under BUILD, the BVHs
under OUT and the ``.time`` files the stage commands wrote) and makes one row per pair: the
stage wall times, the fit's stop reason, the GP's largest predictive variance along the path,
and the transition's plausibility figures against the clips' own 2 s
(:func:`lsopa_cli.evaluation.metrics.plausibility`: skating, sinking, speed and the animator's
measures -- novelty, legs, root dip, seam acceleration, stillness; feet and ground from
:mod:`lsopa_cli.body`), worst first. ``failed_limits`` lists the limits of
:data:`lsopa_cli.evaluation.pairs.LIMITS` a row misses (``still`` among them; it is read apart).
"""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path

import numpy as np

from .artifacts import read_artifact
from .batch import check_path, clip_keys, pair_name, read_pairs
from .errors import InputError, printable
from .evaluation.pairs import LIMITS, checks, measure_bvh
from .fileio import atomic_write, read_bounded, same_file, write_json
from .guard import check_not_over
from . import formats
from .formats.cmu_rates import cmu_trial
from .stage_data import LatentTransition, PoseTransition, from_artifact
from .stages.ingest import read_clip
from .transition.gap import transition_frame_count

TIMED_STAGES = ("ingest_a", "ingest_b", "init", "fit", "solve", "refit", "export")


# --- pairs ---------------------------------------------------------------------------------------

def library_clips(folder: str, warn=None) -> list[str]:
    """The clips under `folder` (recursively), sorted: every file of a registered format, those
    that need a companion file (an AMC's ASF) only where ingest finds it. A clip whose path
    make or a shell would act on (batch.check_path: a space, a backquote, a byte that is not
    UTF-8) is refused with one error: the pairs file must be one every batch engine can run."""
    root = Path(folder)
    if not root.is_dir():
        raise InputError("not a folder of clips", folder)
    known = formats.suffixes()
    clips = []
    # Sorted by the bytes of the name, so a non-UTF-8 name sorts too and the order is stable.
    for path in sorted((p for p in root.rglob("*") if p.suffix.lower() in known and p.is_file()),
                       key=lambda p: os.fsencode(p)):
        check_path(str(path), "clip path")
        companion = formats.format_of(path).companion
        if companion is not None and not companion.find(path).is_file():
            if warn:
                warn(printable(f"{path}: left out, no {companion.find(path).name} next to it"))
            continue
        clips.append(str(path))
    return clips


def skeleton_signature(clip: str) -> tuple:
    """The parents list of a clip's skeleton (joint order as ingest makes it), read as cheaply
    as its format allows (a BVH's header, an AMC's ASF): two clips with the same signature have
    the same topology, which is what a blend needs (Skeleton.same_topology)."""
    fmt = formats.format_of(clip)
    if fmt.parents is not None:
        return tuple(fmt.parents(clip))
    return tuple(int(p) for p in read_clip(clip)[0].skeleton.parents)


def make_pairs(folder: str, mode: str, clip_from: str | None = None, to: str | None = None,
               subject: str | None = None, warn=None, output=None) -> list[tuple[str, str]]:
    """Ordered (A, B) pairs of clips for one of the modes: "all", "from", "within". `output`
    (the pairs file to write) must not be one of the clips found."""
    if mode == "from":
        if not clip_from or not to:
            raise InputError("--from A needs --to DIR")
        check_path(clip_from, "--from clip path")
        found = library_clips(to, warn)
        check_not_over(output, found + [clip_from], "a clip of the library")
        targets = [c for c in found if not same_file(c, clip_from)]
        candidates = [(clip_from, b) for b in targets]
    else:
        clips = library_clips(folder, warn)
        check_not_over(output, clips, "a clip of the library")
        if mode == "within":
            want = int(subject) if subject is not None and formats.is_count(str(subject)) else None
            if want is None:
                raise InputError(f"--within needs a CMU subject number, got {subject!r}")
            clips = [c for c in clips if (cmu_trial(c) or (None,))[0] == want]
        candidates = [(a, b) for a in clips for b in clips if a != b]
    signature = {}
    for c in dict.fromkeys(c for pair in candidates for c in pair):
        signature[c] = skeleton_signature(c)
    pairs = [(a, b) for a, b in candidates if signature[a] == signature[b]]
    if not pairs:
        raise InputError("no pairs of clips with the same skeleton", folder if mode != "from" else to)
    return pairs


def pairs_text(pairs: list[tuple[str, str]], header: str) -> str:
    return f"# {header}\n" + "".join(f"{a} {b}\n" for a, b in pairs)


# --- the transition table ------------------------------------------------------------------------

def _seconds(path: Path) -> float | None:
    try:   # a time file is a line; a FIFO or a huge file in its place is no time, not a hang
        return round(float(read_bounded(path, 64, "time file").decode("ascii").strip()), 3)
    except (InputError, UnicodeDecodeError, ValueError, OverflowError):
        return None


def pair_row(a: str, b: str, build: Path, out: Path, keys: dict, window_s: float = 2.0) -> dict:
    """One pair's row of the table, from its artifacts, BVH and stage times."""
    name = pair_name(keys[a], keys[b])
    d = build / "pairs" / name
    bvh = out / f"{name}.bvh"
    art = read_artifact(d / "refit.h5", "refit", "table")         # holds every earlier group too
    solve_cfg = json.loads(read_artifact(d / "transition.h5", "solve", "table").meta["stage_config"])["solve"]
    clip_a, init, model, trans, refit = from_artifact(art, "clip_a", "init", "model", "transition", "refit")
    n_a = clip_a.motion.n_frames
    cut = {"exit_frame": None, "entry_frame": None, "match_cost": None}
    if isinstance(trans, PoseTransition):
        k = len(trans.rotations)
        if trans.exit_frame is not None:              # solve.search: A ends at its exit frame
            n_a = int(trans.exit_frame) + 1
            cut = {"exit_frame": int(trans.exit_frame), "entry_frame": int(trans.entry_frame),
                   "match_cost": round(float(trans.match_cost), 3)}
    else:
        k = transition_frame_count(int(refit.n_transition), float(init.model_fps), float(clip_a.motion.fps))
    figures = {f: round(float(v), 4) for f, v in measure_bvh(bvh, n_a, n_a + k, window_s).items()}
    # N' as solved (solve.frames: auto chooses it): the model frames the K output frames span.
    n_frames = (int(solve_cfg["frames"]) if solve_cfg["frames"] != "auto" else
                max(1, int(round((k + 1) * float(init.model_fps) / float(clip_a.motion.fps))) - 1))
    times = {"ingest_a": build / "clips" / f"{keys[a]}.h5.time", "ingest_b": build / "clips" / f"{keys[b]}.h5.time",
             "init": d / "init.h5.time", "fit": d / "model.h5.time", "solve": d / "transition.h5.time",
             "refit": d / "refit.h5.time", "export": out / f"{name}.bvh.time"}
    variance = trans.variance if isinstance(trans, LatentTransition) else None
    return {"a": a, "b": b, "frames": n_frames,
            "method": solve_cfg["method"] if trans.method is None else trans.method, **cut,
            **{f"t_{s}_s": _seconds(p) for s, p in times.items()},
            "fit_stop_reason": model.stop_reason,
            "max_variance": None if variance is None else round(float(np.max(variance)), 4),
            **figures,
            "skate_ratio": round(figures["skate_cm"] / max(figures["clips_skate_cm"], 1e-9), 3),
            "failed_limits": [c for c, ok in checks(figures, n_frames).items() if not ok], "bvh": str(bvh)}


def transition_table(pairs_path: str, build: str, out: str) -> list[dict]:
    """Rows for every pair of the pairs file, worst first: most limits failed, then the largest
    skating and joint-speed ratios."""
    pairs = read_pairs(pairs_path)
    keys = clip_keys(sorted({c for pair in pairs for c in pair}))
    rows = [pair_row(a, b, Path(build), Path(out), keys) for a, b in pairs]
    rows.sort(key=lambda r: (-len(r["failed_limits"]), -r["skate_ratio"], -r["speed_ratio"], r["a"], r["b"]))
    return rows


COLUMNS = (["a", "b", "frames", "method", "exit_frame", "entry_frame", "match_cost"] + [f"t_{s}_s" for s in TIMED_STAGES]
           + ["fit_stop_reason", "max_variance", "skate_cm", "clips_skate_cm", "skate_ratio", "penetration_pct",
              "speed_ratio", "novelty_ratio", "legs_ratio", "root_dip_pct", "seam_acc_ratio",
              "foot_level_pct", "root_speed_ratio", "turning_deg", "required_turning_deg", "still_s", "clips_still_s",
              "failed_limits", "bvh"])


def write_table(rows: list[dict], csv_path: str, protect=()) -> tuple[str, str]:
    """Write the table as CSV and, next to it, as JSON (with the limits); return both paths.
    Neither may be one of the files in `protect` (the pairs file, its clips, the BVHs read)."""
    json_path = str(Path(csv_path).with_suffix(".json"))
    protect = list(protect) + [r["bvh"] for r in rows]
    check_not_over(csv_path, protect, "a file the table reads")
    check_not_over(json_path, protect + [csv_path], "a file the table reads", "the table's JSON")
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(COLUMNS)
    for r in rows:
        writer.writerow(["" if r[c] is None else (";".join(r[c]) if c == "failed_limits" else r[c]) for c in COLUMNS])
    with atomic_write(csv_path) as fh:
        fh.write(buf.getvalue())
    write_json(json_path, {"limits": LIMITS, "rows": rows})
    return csv_path, json_path
