"""Stage 4, solve: the transition, by the method named in solve.method (see transition.methods).

A latent method (lsopa, linear, random) gives the N' transition latents between A's last and B's
first latent, decoded here to features with their GP predictive variance. A pose method
(slerp, hermite, continuation) needs no model: it fills the blend's gap between A's last frame
and B's first (B placed by the root rule of transition.gap) with local rotations and root
positions at A's frame rate, and the group says kind = poses.
"""

from __future__ import annotations

from ..transition import methods
from ..transition.gap import blend_gap, transition_frame_count
from ..stage_data import pose_map
from ..stage_data import motion_from_group


def solve(model_art, config: dict) -> dict:
    method = methods.get(config["solve"]["method"])
    if method.uses_model:
        model = model_art["model"]
        f = pose_map(model)
        group = method.solve(model["X"], int(model["starts"][1]), f, config)
        group.update(kind="latents", features=f.mean(group["latents"]), variance=f.variance(group["latents"]))
    else:
        a, b = motion_from_group(model_art["clip_a"]), motion_from_group(model_art["clip_b"])
        k = transition_frame_count(int(config["solve"]["frames"]), float(model_art["init"]["model_fps"]), a.fps)
        rotations, root = method.fill(blend_gap(a, b, k))
        group = {"kind": "poses", "rotations": rotations, "root_positions": root}
    group["method"] = method.name
    return {**model_art.groups, "transition": group}
