"""The bounds every untrusted input is held to (files, names, configs, artifacts), in one place.

Each bound is far above what real use needs and far below what exhausts a 2-core, few-GB
machine; the reason for each value is next to it. An input past a bound is refused with one
clear error naming the bound, before the work (or the memory) it would cost is spent.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Limits:
    # --- text files read whole -------------------------------------------------------------------
    # A config is a few hundred bytes (configs/default.yaml is under 4 kB); 1 MB is any sane one.
    config_bytes: int = 1 << 20
    # A pairs file line is two paths (~80 bytes): the README's 1,000-clip library (999,000
    # pairs) is ~80 MB; 512 MB leaves room for long paths and stays far from /dev/zero.
    pairs_bytes: int = 512 << 20
    # --- YAML ---------------------------------------------------------------------------------------
    # The config nests 4 deep (fit.bounds.alpha[0]); 20 levels is generous and far from the
    # ~1000 Python frames the composer would need to overflow.
    yaml_depth: int = 20
    # Nodes a document may expand to through its aliases: a config has ~60 nodes; an alias bomb
    # (each anchor repeated 9 times, 9 levels) reaches 10^9. 10,000 admits any real reuse.
    yaml_expanded_nodes: int = 10_000
    # --- clips ---------------------------------------------------------------------------------------
    # 100,000 frames is 14 min at 120 fps (the longest CMU takes run a few minutes); its
    # 31-joint rotations take 220 MB, a stage a few times that. A 1,000,000-frame clip would
    # need ~7 GB at ingest alone.
    clip_frames: int = 100_000
    # --- model rate ------------------------------------------------------------------------------------
    # init.model_fps: the fastest capture rate of the supported data is 120 Hz (CMU); a model
    # above its clips' rate only interpolates, and the 10 s transition bound times 240 fps is
    # 2,400 frames, still a solvable path.
    model_fps: float = 240.0
    # --- previews --------------------------------------------------------------------------------------
    # A .png strip of more than 64 stick figures is unreadable at any width (and each is drawn
    # in full: 100,000 of them would take hours).
    preview_frames: int = 64
    # --- artifacts ---------------------------------------------------------------------------------------
    # The datasets of a real artifact (two clips, the features, both models, the transition)
    # sum to 2-4 times the clips' rotations; 8 times, plus a fixed 64 MB for the small
    # groups and the transition (at most 10 s at the model rate), is the budget a file's
    # declared sizes must keep before a byte is read.
    artifact_factor: float = 8.0
    artifact_slack_bytes: int = 64 << 20
    # Groups nest 3 deep (init/spec/...); deeper is not an lsopa artifact.
    artifact_depth: int = 6
    # A rotation matrix read from an artifact must be orthonormal with determinant +1 to this
    # (float64 Euler-to-matrix products are exact to ~1e-15; a slerped pose to ~1e-12).
    rotation_tolerance: float = 1e-6
    # Characters of a value quoted in an error message (a value can be a megabyte).
    quote_chars: int = 60
    # The longest error line (path and message) the CLI prints.
    message_chars: int = 2000


LIMITS = Limits()
