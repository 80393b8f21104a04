"""Stage 4, solve: the transition, by the method named in solve.method (see transition.methods).

A latent method (lsopa, linear, random) gives the N' transition latents between A's last and B's
first latent, decoded here to features with their GP predictive variance. A pose method
(slerp, hermite, continuation) needs no model: it fills the blend's gap between A's last frame
and B's first (B placed by the root rule of transition.gap) with local rotations and root
positions at A's frame rate: a PoseTransition (its group says kind = poses). With
``place_b=False`` (gap filling, where B's placement is the truth) B stays where it is.
"""

from __future__ import annotations

from ..errors import InputError
from ..stage_data import Clip, InitData, LatentTransition, Model, PoseTransition, SkippedModel, Transition
from ..transition import methods
from ..transition.gap import blend_gap, given_gap, transition_frame_count


def solve(clip_a: Clip, clip_b: Clip, init: InitData, model: Model | SkippedModel, config: dict,
          place_b: bool = True) -> Transition:
    method = methods.get(config["solve"]["method"])
    if method.uses_model:
        if model.skipped:
            raise InputError(f"method {method.name} needs the fitted model, but the fit was skipped "
                             f"({model.reason}): run fit again with solve.method: {method.name}")
        gp = model.gpdm()
        found = method.solve(model.X, int(model.starts[1]), gp, config)
        return LatentTransition(method=method.name, features=gp.predict(found["latents"]),
                                variance=gp.predict_var(found["latents"]), **found)
    a, b = clip_a.motion, clip_b.motion
    k = transition_frame_count(int(config["solve"]["frames"]), float(init.model_fps), a.fps)
    gap = (blend_gap if place_b else given_gap)(a, b, k)
    if config["solve"].get("library"):
        from ..graph_library import library_graph
        gap.library = library_graph(config["solve"]["library"], a.skeleton)[0]
    rotations, root = method.fill(gap)
    return PoseTransition(rotations, root, method=method.name)
