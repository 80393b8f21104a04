"""Stage 4, solve: the transition, by the method named in solve.method (see transition.methods).

A latent method (lsopa, linear, random) gives the N' transition latents between A's last and B's
first latent, decoded here to features with their GP predictive variance. A pose method
(slerp, hermite, continuation) needs no model: it fills the blend's gap between A's last frame
and B's first (B placed by the root rule of transition.gap) with local rotations and root
positions at A's frame rate: a PoseTransition (its group says kind = poses).
"""

from __future__ import annotations

from ..stage_data import Clip, InitData, LatentTransition, Model, PoseTransition, Transition
from ..transition import methods
from ..transition.gap import blend_gap, transition_frame_count


def solve(clip_a: Clip, clip_b: Clip, init: InitData, model: Model, config: dict) -> Transition:
    method = methods.get(config["solve"]["method"])
    if method.uses_model:
        gp = model.gpdm()
        found = method.solve(model.X, int(model.starts[1]), gp, config)
        return LatentTransition(method=method.name, features=gp.predict(found["latents"]),
                                variance=gp.predict_var(found["latents"]), **found)
    a, b = clip_a.motion, clip_b.motion
    k = transition_frame_count(int(config["solve"]["frames"]), float(init.model_fps), a.fps)
    gap = blend_gap(a, b, k)
    if config["solve"].get("library"):
        from ..graph_library import library_graph
        gap.library = library_graph(config["solve"]["library"], a.skeleton)[0]
    rotations, root = method.fill(gap)
    return PoseTransition(rotations, root, method=method.name)
