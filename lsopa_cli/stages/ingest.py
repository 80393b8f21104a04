"""Stage 1, ingest: a clip of any format in the registry of :mod:`lsopa_cli.formats` (BVH, CMU
ASF/AMC) -> a Clip (skeleton and per-frame arrays, and the files they came from)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from ..errors import ClipOptions, InputError, printable
from ..fileio import check_clip_frames, display_path, sha256_file
from .. import formats
from ..body import legs
from ..formats import FPS_OPTION, MAX_FPS, MIN_FPS
from ..rate_check import double_rate_warning
from ..setup_frames import frames_needed, leading_setup_frames
from ..skeleton import Motion, global_transforms, joint_positions
from ..stage_data import Clip, slice_motion


def parse_frame_range(text: str | None) -> tuple[int | None, int | None]:
    """'START:END' (0-based, END exclusive, either may be empty) -> (start, end)."""
    if text is None:
        return None, None
    parts = text.split(":")
    try:
        if len(parts) != 2:
            raise ValueError
        start, end = (int(p) if p.strip() else None for p in parts)
    except ValueError:
        raise InputError(f"--frames must be START:END (frame numbers, e.g. 0:240), got {text!r}") from None
    if (start is not None and start < 0) or (end is not None and end < 0):
        raise InputError(f"--frames values must be >= 0, got {text!r}")
    return start, end


# Real CMU takes at their true rates: 99th-percentile joint speed 2.2-6.8 m/s (walks, dance,
# runs, kicks). Twice the top of that is not human motion at the stated rate: a wrong frame rate.
FAST_M_S = 14.0


def joint_speed_p99(motion: Motion, positions: np.ndarray | None = None) -> float:
    """99th percentile over frames and joints of the joints' speed (m/s); 0 under two frames.
    `positions`: the motion's joint_positions, when the caller has them already."""
    if motion.n_frames < 2:
        return 0.0
    p = (joint_positions(motion) if positions is None else positions) * motion.skeleton.unit_cm
    return float(np.percentile(np.linalg.norm(np.diff(p, axis=0), axis=-1), 99)) * motion.fps / 100.0


MAX_JOINTS = 500   # deeper or larger hierarchies are refused at ingest, not half-handled later


def read_clip(path: str, asf: str | None = None, fps: float | None = None,
              options: ClipOptions = ClipOptions()) -> tuple[Motion, dict]:
    """Read a clip file into a Motion, and provenance facts about it. The reader is the one the
    format registry names for the file's suffix; `asf` is the clip's companion file, if its
    format has one. `options`: what the calling command names its options, for the hints."""
    if not Path(path).is_file():
        raise InputError("no such file", path)
    if fps is not None and not (np.isfinite(fps) and MIN_FPS <= fps <= MAX_FPS):
        raise InputError(f"{options.fps} must be a frame rate from {MIN_FPS:g} to {MAX_FPS:g}, got {fps}")
    fmt = formats.format_of(path)
    info = {"source_format": fmt.name}
    if fmt.companion is None and asf is not None:
        takes = ", ".join(s for f in formats.FORMATS if f.companion for s in f.suffixes)
        raise InputError(f"{options.companion} applies to {takes} clips only", path)
    if fmt.companion is not None and asf is None and not Path(fmt.companion.find(path)).is_file():
        raise InputError(f"no {fmt.companion.suffix} file for this clip: looked for {fmt.companion.find(path)}; "
                         f"give one with {options.companion} FILE", path)
    motion, read_info = fmt.read(path, companion=asf, fps=fps)
    notes = [note.replace(FPS_OPTION, options.fps) for note in read_info.pop("notes")]
    if fmt.companion is not None:
        key = fmt.companion.suffix.lstrip(".")
        other = str(asf) if asf is not None else str(fmt.companion.find(path))
        info.update({f"{key}_path": display_path(other), f"{key}_sha256": sha256_file(other)})
    info.update(read_info)
    check_clip_frames(motion.n_frames, motion.fps, path)
    if motion.skeleton.n_joints > MAX_JOINTS:
        raise InputError(f"the skeleton has {motion.skeleton.n_joints} joints; lsopa handles at most "
                         f"{MAX_JOINTS} (real capture skeletons, fingers included, have under 200)", path)
    info.update(source_path=display_path(path), source_sha256=sha256_file(path), notes=notes)
    return motion, info


def ingest(path: str, config: dict, asf: str | None = None, fps: float | None = None,
           frames: str | None = None, keep_tpose: bool | None = None, warn=None,
           options: ClipOptions = ClipOptions()) -> tuple[Clip, list]:
    """The clip and the files it was read from [(path, sha256)]. `options`: what the calling
    command names its options, for the hints in the warnings and errors."""
    warn = warn or (lambda msg: print(f"warning: {printable(msg)}", file=sys.stderr))
    motion, info = read_clip(path, asf, fps, options)
    for note in info.pop("notes"):
        warn(f"{path}: {note}")
    keep = config["ingest"]["keep_tpose"] if keep_tpose is None else keep_tpose
    start, end = parse_frame_range(frames)
    first = 0
    head = slice(0, frames_needed())
    g_rot, g_pos = global_transforms(motion.skeleton, motion.rotations[head], motion.root_positions[head])
    setup = leading_setup_frames(g_pos * motion.skeleton.unit_cm, g_rot[:, 0])
    if setup and not keep and (start is None or start == 0):
        warn(f"{path}: the first {setup} frame(s) are an added T-pose (and its ease-in), not motion; "
             f"left out (keep them with {options.keep_tpose})")
        first = setup
    start = first if start is None else max(start, first)
    end = motion.n_frames if end is None else end
    if end > motion.n_frames or start >= end:
        raise InputError(f"--frames {frames} is outside the clip's {motion.n_frames} frames", path)
    motion = slice_motion(motion, start, end)
    positions = joint_positions(motion)     # once, for the speed check and the feet
    speed = joint_speed_p99(motion, positions)
    if speed > FAST_M_S:
        warn(f"{path}: its joints move at {speed:.1f} m/s (99th percentile) at {motion.fps:g} fps, over twice "
             f"the fastest typical human motion (about {FAST_M_S / 2:g} m/s): is the frame rate right? "
             f"(give {options.fps} if not)")
    ankles = [leg.ankle for leg in legs(motion.skeleton)]
    if ankles:
        feet = positions[:, ankles] * motion.skeleton.unit_cm
        double = double_rate_warning(feet, motion.fps, options.fps)
        if double:
            warn(f"{path}: {double}")
    clip = Clip(motion, {**info, "first_frame": start, "setup_frames_dropped": first})
    inputs = [(info["source_path"], info["source_sha256"])]
    companion = formats.format_of(path).companion
    if companion is not None:
        key = companion.suffix.lstrip(".")
        inputs.append((info[f"{key}_path"], info[f"{key}_sha256"]))
    return clip, inputs
