"""Stage 2, init: context windows of A and B -> standardised pose features Y and PCA latents X0."""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..features import fit_spec, raw_features, reference_rotations, standardise
from ..models.pca import PCA
from ..motion_ops import sample
from ..stage_data import Clip, InitData


def window_times(n_frames: int, fps: float, context: int, model_fps: float, at_end: bool) -> np.ndarray:
    """Sample times (seconds) of a context window: the clip's last (or first) `context` frames at
    the model rate, ending exactly on the clip's last frame (starting on its first)."""
    steps = np.arange(context) / model_fps
    if at_end:
        return (n_frames - 1) / fps - steps[::-1]
    return steps


def init(clip_a: Clip, clip_b: Clip, config: dict, warn=None) -> InitData:
    """The features and starting latents of A's and B's context windows."""
    cfg = config["init"]
    a, b = clip_a.motion, clip_b.motion
    if not a.skeleton.same_topology(b.skeleton):
        raise InputError(
            f"A and B have different skeletons ({a.skeleton.n_joints} joints, root "
            f"'{a.skeleton.names[0]}' vs {b.skeleton.n_joints} joints, root '{b.skeleton.names[0]}'); "
            "lsopa blends clips of one skeleton topology (no retargeting)",
            clip_b.where,
        )
    renamed = [(x, y) for x, y in zip(a.skeleton.names, b.skeleton.names) if x != y]
    if renamed and warn is not None:
        warn(f"A and B name their joints differently ({len(renamed)} of {a.skeleton.n_joints}, e.g. "
             f"'{renamed[0][0]}' / '{renamed[0][1]}'); the hierarchies match, so joints are paired by "
             "their place in it")
    model_fps = float(cfg["model_fps"])
    windows = []
    for name, clip, motion, context, at_end in (("A", clip_a, a, cfg["context_a"], True),
                                                ("B", clip_b, b, cfg["context_b"], False)):
        needed = (context - 1) / model_fps
        have = (motion.n_frames - 1) / motion.fps
        if have + 1e-9 < needed:
            key = "init.context_a" if at_end else "init.context_b"
            raise InputError(
                f"clip {name} is shorter than its context window: {motion.n_frames} frames at "
                f"{motion.fps:g} fps ({have:.2f} s) but {key} = {context} frames at {model_fps:g} fps "
                f"needs {needed:.2f} s; lower {key}",
                clip.where,
            )
        times = window_times(motion.n_frames, motion.fps, context, model_fps, at_end)
        rot, pos = sample(motion.rotations, motion.root_positions, motion.fps, times)
        # B's lengths in A's unit, so root heights and speeds are comparable.
        windows.append((rot, pos * (motion.skeleton.unit_cm / a.skeleton.unit_cm)))

    reference = reference_rotations([w[0] for w in windows])
    raw = np.concatenate([raw_features(r, p, model_fps, reference) for r, p in windows])
    spec = fit_spec(raw, reference)
    Y = standardise(raw, spec)
    q = int(cfg["q"])
    if q > min(Y.shape):
        raise InputError(f"config key 'init.q' = {q} exceeds the {min(Y.shape)} dimensions of the data")
    pca = PCA(q).fit(Y)
    # Scale the latents so the first component has unit variance: the kernel presets (widths ~ 1)
    # then start at a sensible scale whatever D is.
    X0 = pca.transform(Y) / np.sqrt(pca.explained_variance_[0])
    n_a = len(windows[0][0])
    return InitData(Y=Y, raw=raw, X0=X0, starts=np.array([0, n_a], dtype=np.int64), spec=spec,
                    model_fps=model_fps, pca_explained_variance=pca.explained_variance_)
