"""`lsopa plot`: transitions between two unrelated clips, one filmstrip row per method (by default
LSOPA, LI and RI: the paper's Figure 4), and the latent paths of the latent methods (its
Figures 1 and 3). There is no ground truth here: this is for looking."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..motion_ops import heading
from ..skeleton import global_transforms
from ..stages.export import decode_transition
from ..stages.ingest import ingest
from .figures import filmstrip_figure, latent_figure
from ..transition import methods as registry
from ..transition.gap import blend_gap, transition_frame_count
from ..pipeline import ClipInput
from .runner import fit_model, transition_for


def compare_blend(clip_a: ClipInput, clip_b: ClipInput, config, out_dir, warn=None,
                  methods=("lsopa", "linear", "random")) -> list[Path]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    a, b = (ingest(str(c.path), config, asf=c.asf, fps=c.fps, warn=warn)[0].motion for c in (clip_a, clip_b))
    fitted = fit_model(a, b, config)
    paths, variances, rows = {}, {}, []
    k = transition_frame_count(int(config["solve"]["frames"]), float(config["init"]["model_fps"]), a.fps)
    gap = blend_gap(a, b, k)
    ends = (gap.a_rotations[-1:], gap.a_root[-1:]), (gap.b_rotations[:1], gap.b_root[:1])
    for method in methods:
        if registry.get(method).uses_model:
            solved, refitted = transition_for(fitted, config, method)
            rots, pos, _ = decode_transition(fitted.init, refitted, a.fps, a.root_positions[-1],
                                             float(heading(a.rotations[-1, 0])), b_position=gap.b_root[0],
                                             b_heading=float(heading(gap.b_rotations[0, 0])),
                                             seam=config["export"]["seam"], headings=gap.headings)
            paths[method] = solved.latents
            variances[method] = solved.variance
        else:
            rots, pos = registry.get(method).fill(gap)
            rots = np.concatenate([ends[0][0], rots, ends[1][0]])
            pos = np.concatenate([ends[0][1], pos, ends[1][1]])
        _, p = global_transforms(a.skeleton, rots, pos)
        rows.append((method, p * a.skeleton.unit_cm))
    title = f"{Path(clip_a.path).name} -> {Path(clip_b.path).name}: A's last frame, transition, B's first frame"
    filmstrip_figure(rows, a.skeleton.parents, out / "filmstrip.png", title)
    m = fitted.model
    latent_figure(m.X, int(m.starts[1]), paths, out / "latent.png",
                  f"{Path(clip_a.path).name} -> {Path(clip_b.path).name}", variances)
    return [out / "filmstrip.png", out / "latent.png"]
