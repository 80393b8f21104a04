"""`lsopa plot`: transitions between two unrelated clips, one filmstrip row per method (by default
LSOPA, LI and RI: the paper's Figure 4), and the latent paths of the latent methods (its
Figures 1 and 3). Each row is what `lsopa blend` writes with that method (the runner's chain,
finishing included). There is no ground truth here: this is for looking."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ClipOptions, InputError
from ..pipeline import Chain, ClipInput, with_method
from ..skeleton import global_transforms
from ..stage_data import LatentTransition
from .figures import filmstrip_figure, latent_figure


def compare_blend(clip_a: ClipInput, clip_b: ClipInput, config, out_dir, warn=None,
                  methods=("lsopa", "linear", "random")) -> list[Path]:
    """filmstrip.png (A's last frame, the transition, B's first, per method) and, when a method
    uses the model, latent.png; returns the paths written."""
    if config["solve"]["frames"] == "auto":
        raise InputError("plot compares methods at one length: give --frames N' (solve.frames: auto is for blend and solve)")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    # plot has --asf-a/--fps-a but no --keep-tpose: its hints name the config key instead
    options = tuple(ClipOptions.of_clip(which, keep_tpose_flag=False) for which in ("a", "b"))
    chain = Chain(clip_a, clip_b, options=options, **({"warn": warn} if warn else {}))
    paths, variances, rows, model = {}, {}, [], None
    for method in methods:
        made = chain.run(with_method(config, method))
        frames, trans = made["frames"], made["transition"]
        if isinstance(trans, LatentTransition):
            paths[method], variances[method], model = trans.latents, trans.variance, made["model"]
        rots = np.concatenate([frames.a_rotations[-1:], frames.rotations, frames.b_rotations[:1]])
        pos = np.concatenate([frames.a_root[-1:], frames.root_positions, frames.b_root[:1]])
        _, p = global_transforms(frames.skeleton, rots, pos)
        rows.append((method, p * frames.skeleton.unit_cm))
    names = f"{Path(clip_a.path).name} -> {Path(clip_b.path).name}"
    sk = made["clip_a"].motion.skeleton
    filmstrip_figure(rows, sk.parents, out / "filmstrip.png", f"{names}: A's last frame, transition, B's first frame")
    written = [out / "filmstrip.png"]
    if model is not None:
        latent_figure(model.X, int(model.starts[1]), paths, out / "latent.png", names, variances)
        written.append(out / "latent.png")
    return written
