"""Stage 4, solve: the transition, by the method named in solve.method (see transition.methods).

A latent method (lsopa, linear, random) gives the N' transition latents between A's last and B's
first latent, decoded here to features with their GP predictive variance. A pose method
(slerp, hermite, continuation, inertialization, dead_blending) needs no model: it fills the
blend's gap between A's last frame and B's first (B placed by the root rule of transition.gap)
with local rotations and root positions at A's frame rate: a PoseTransition (its group says
kind = poses). With ``place_b=False`` (gap filling, where B's placement is the truth) B stays
where it is.

Before that, solve.search (pose methods) moves A's exit and B's entry to a well-matching pair of
frames near the clips' ends (transition.search proposes the best-matching few, transition.cut_choice
keeps the first whose finished transition is no less plausible than the ends'; not for a gap the
method makes of the clips' own frames, which picks its own joins), and solve.frames: auto sets
N' from what the transition must cover (transition.length); the transition records both.
"""

from __future__ import annotations

import copy

import numpy as np

from ..errors import InputError
from ..stage_data import Clip, InitData, LatentTransition, Model, PoseTransition, SkippedModel, Transition
from ..transition import methods
from ..transition.gap import blend_gap, given_gap, transition_frame_count
from ..transition.length import LENGTH, auto_seconds, model_frames
from ..transition.cut_choice import choose_cut, judged_figures
from ..transition.search import Cut, at_rate, cut_clips, find_cuts


def solve(clip_a: Clip, clip_b: Clip, init: InitData, model: Model | SkippedModel, config: dict,
          place_b: bool = True) -> Transition:
    method = methods.get(config["solve"]["method"])
    if method.uses_model:                                  # (config allows solve.search for pose methods only)
        config = _length(clip_a.motion, clip_b.motion, config, float(init.model_fps))[2]
        if model.skipped:
            raise InputError(f"method {method.name} needs the fitted model, but the fit was skipped "
                             f"({model.reason}): run fit again with solve.method: {method.name}")
        gp = model.gpdm()
        found = method.solve(model.X, int(model.starts[1]), gp, config)
        return LatentTransition(method=method.name, features=gp.predict(found["latents"]),
                                variance=gp.predict_var(found["latents"]), **found)
    make = lambda cut: _pose_transition(clip_a, clip_b, cut, init, config, method, place_b)  # noqa: E731
    cuts = _cuts(clip_a.motion, clip_b.motion, config, method, float(init.model_fps))
    if len(cuts) == 1:                                     # no search, or nothing matches better than the ends
        return make(cuts[0])
    trans, declined = choose_cut(cuts, make, lambda t: _judged(clip_a, clip_b, t, init, config, place_b))
    trans.declined = declined
    return trans


def _cuts(a, b, config: dict, method, model_fps: float) -> list:
    """solve.search's candidate cuts, best-matching first, the clips' ends last ([None]: no search)."""
    if config["solve"].get("search") is None:
        return [None]
    n_frames = config["solve"]["frames"]
    # The match is for a transition of the asked length; an automatic one is not known before
    # the cut, so its shortest is assumed.
    gap_s = LENGTH.min_s if n_frames == "auto" else (int(n_frames) + 1) / model_fps
    # A gap the method makes of the clips' own frames (continuation's motion graph) is joined
    # where the frames look alike, from A's last frame on and into B's first: the graph picks its
    # own joins, so the ends stay. (Moved, on both pairs suites at N' 60 and 120, they made the
    # transitions stand still longer, the longest still run 0.021 -> 0.029 s and 0.034 -> 0.091 s
    # on average, for a little less novelty and seam acceleration: the cost prefers slow frames
    # across a long gap.)
    seconds = 0.0 if method.own_frames(gap_s) else float(config["solve"]["search"])
    return find_cuts(a, at_rate(b, a.fps), seconds, gap_s)


def _length(a, b, config: dict, model_fps: float):
    """(N', (seconds, parts) or None, config with N' in it) for clips A and B as cut."""
    n_frames = config["solve"]["frames"]
    if n_frames != "auto":
        return int(n_frames), None, config
    seconds, parts = auto_seconds(a, at_rate(b, a.fps))
    config = copy.deepcopy(config)
    config["solve"]["frames"] = model_frames(seconds, model_fps)
    return config["solve"]["frames"], (seconds, np.array([parts["pose_s"], parts["speed_s"], parts["turn_s"]])), config


def _judged(clip_a: Clip, clip_b: Clip, trans: PoseTransition, init: InitData, config: dict, place_b: bool):
    """transition.cut_choice.judged_figures of a candidate's transition, on the clips as it cuts them."""
    cut = Cut(int(trans.exit_frame), int(trans.entry_frame), 0.0, 0.0)
    a, b = cut_clips(clip_a.motion, clip_b.motion, cut)
    n_frames = config["solve"]["frames"]
    if n_frames == "auto":
        n_frames = model_frames(float(trans.length_s), float(init.model_fps))
    return judged_figures(a, b, trans.rotations, trans.root_positions, int(n_frames), bool(config["export"]["feet"]),
                          place_b)


def _pose_transition(clip_a: Clip, clip_b: Clip, cut, init: InitData, config: dict, method,
                     place_b: bool) -> PoseTransition:
    """The pose method's transition from A's exit to B's entry of `cut` (None: the clips' ends)."""
    a, b = (clip_a.motion, clip_b.motion) if cut is None else cut_clips(clip_a.motion, clip_b.motion, cut)
    fps = float(init.model_fps)
    n_frames, length, config = _length(a, b, config, fps)
    k = transition_frame_count(n_frames, fps, a.fps)
    gap = (blend_gap if place_b else given_gap)(a, b, k, config["solve"])
    gap.context_s = (init.n_a / fps, (len(init.Y) - init.n_a) / fps)
    if config["solve"].get("library"):
        from ..graph_library import library_graph
        gap.library = library_graph(config["solve"]["library"], a.skeleton)[0]
    rotations, root = method.fill(gap)
    found = {} if cut is None else {"exit_frame": cut.exit_frame, "entry_frame": cut.entry_frame,
                                    "match_cost": cut.cost, "end_cost": cut.end_cost}
    if length is not None:
        found.update(length_s=length[0], length_parts=length[1])
    return PoseTransition(rotations, root, method=method.name, **found)
