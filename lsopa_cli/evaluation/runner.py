"""Run the gap-filling test: cut a gap out of a take, fill it with every method, measure.

Every method goes through the runner's chain (pipeline.Chain) as `lsopa blend` does, in memory,
with the same config, from init on: A and B are cut from the take (no ingest), and B's placement
is fixed (it is ground truth, place_b=False), so a latent method's rebuilt root lands on B's
first frame and a pose method fills the gap with B where the take has it. The latent methods
(lsopa, linear = LI, random = RI) share one fit (it does not depend on the method); each gets
its own solve, refit and export. What is measured is export's frames, finished as `lsopa blend`
finishes them.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field

import numpy as np

from ..body import Ground, contact_ground, motion_foot_points_cm, planted_clearance
from ..errors import InputError
from ..pipeline import Chain, with_method
from ..setup_frames import leading_setup_frames
from ..skeleton import Motion, global_transforms
from ..stage_data import Clip, LatentTransition, slice_motion
from ..stages.ingest import read_clip
from ..transition import methods as registry
from ..transition.gap import transition_frame_count
from . import metrics
from .cases import Case


@dataclass
class MethodResult:
    rotations: np.ndarray          # [K, J, 3, 3] (feet finished when export.feet is on)
    positions_cm: np.ndarray       # [K, J, 3]
    wall_s: float
    unfinished_cm: np.ndarray | None = None   # [K, J, 3] before the feet were finished
    latents: np.ndarray | None = None      # [N', q] (model methods)
    variance: np.ndarray | None = None     # [N']
    residual_max: float | None = None


@dataclass
class CaseResult:
    case: dict
    truth_cm: np.ndarray           # [K + 2, J, 3] A's last frame, the cut frames, B's first
    parents: np.ndarray
    ground: Ground                 # the take's ground (set-up frames aside), lsopa_cli.body's model
    methods: dict[str, MethodResult] = field(default_factory=dict)
    model_latents: np.ndarray | None = None   # [N, q] fitted latents of A's and B's windows
    n_a: int = 0
    metrics: dict = field(default_factory=dict)


def evaluate_case(case: Case, config: dict, methods, context_s: float | None = None,
                  take: Motion | None = None) -> CaseResult:
    if take is None:
        take, _ = read_clip(case.take, case.asf, case.fps)
    model_fps = float(config["init"]["model_fps"])
    fps = take.fps
    at = lambda model_frame: int(round(model_frame / model_fps * fps))  # noqa: E731
    a_last, b_first = at(case.gap_start - 1), at(case.gap_start + case.gap_length)
    if b_first >= take.n_frames - 1:
        raise InputError(f"gap {case.gap_start}:{case.gap_length} ends beyond the take's "
                         f"{take.n_frames / fps * model_fps:.0f} model frames", case.take)
    k = b_first - a_last - 1
    if k != transition_frame_count(case.gap_length, model_fps, fps):
        raise InputError(f"the take's {fps:g} fps is not a multiple of the model's {model_fps:g} fps", case.take)

    # Context: as configured (or --context), cut short where the take ends.
    wanted = int(round(context_s * model_fps)) if context_s is not None else int(config["init"]["context_a"])
    # A's context never reaches into an added T-pose at the take's start (gap frames keep the
    # file's numbering).
    take_rot, take_cm = global_transforms(take.skeleton, take.rotations, take.root_positions)
    take_cm = take_cm * take.skeleton.unit_cm
    setup = leading_setup_frames(take_cm, take_rot[:, 0])
    ctx_a = min(wanted, int(np.floor((a_last - setup) / fps * model_fps + 1e-9)) + 1)
    ctx_b = min(wanted, int(np.floor((take.n_frames - 1 - b_first) / fps * model_fps + 1e-9)) + 1)
    if min(ctx_a, ctx_b) < 3:
        raise InputError(f"gap {case.gap_start}:{case.gap_length} leaves under 3 context frames on one side", case.take)
    cfg = copy.deepcopy(config)
    cfg["init"]["context_a"], cfg["init"]["context_b"] = ctx_a, ctx_b
    cfg["solve"]["frames"] = case.gap_length
    cfg["solve"]["search"] = None     # the gap is the take's: a moved exit or entry has no truth to meet

    span = int(np.ceil(max(ctx_a, ctx_b) / model_fps * fps)) + 2
    a = slice_motion(take, max(setup, a_last - span), a_last + 1)
    b = slice_motion(take, b_first, min(take.n_frames, b_first + span))
    feet = motion_foot_points_cm(take.skeleton, take.rotations, take.root_positions)
    result = CaseResult(
        case={"name": case.name, "take": case.take, "gap_start": case.gap_start,
              "gap_length": case.gap_length, "fps": fps, "model_fps": model_fps,
              "context_a": ctx_a, "context_b": ctx_b, "transition_frames": k,
              "a_last_frame": a_last, "setup_frames": setup},
        truth_cm=take_cm[a_last: b_first + 1], parents=take.skeleton.parents,
        ground=contact_ground(feet[setup:], fps) if feet.size else Ground(0.0, 0.0))

    chain = Chain(Clip(a), Clip(b), place_b=False)
    model_methods = [m for m in methods if registry.get(m).uses_model]
    fit_s = 0.0
    if model_methods:
        t0 = time.perf_counter()
        fitted = chain.run(with_method(cfg, model_methods[0]), until="fit")["model"]
        fit_s = time.perf_counter() - t0
        result.model_latents = fitted.X
        result.n_a = int(fitted.starts[1])
    for method in methods:
        t0 = time.perf_counter()
        made = chain.run(with_method(cfg, method))
        trans, frames = made["transition"], made["frames"]
        wall = time.perf_counter() - t0 + (fit_s if method in model_methods else 0.0)
        latent = isinstance(trans, LatentTransition)
        result.methods[method] = _result(frames, wall, trans.latents if latent else None,
                                         trans.variance if latent else None,
                                         float(trans.residuals.max()) if method == "lsopa" else None)

    result.metrics = case_metrics(result, take)
    return result


def _result(frames, wall_s: float, latents=None, variance=None, residual=None) -> MethodResult:
    """A method's transition frames (export's: finished when export.feet is on), their joint
    positions, and the positions as the method made them kept beside."""
    sk = frames.skeleton
    rots, pos = frames.unfinished
    raw = global_transforms(sk, rots, pos)[1] * sk.unit_cm
    p = global_transforms(sk, frames.rotations, frames.root_positions)[1] * sk.unit_cm
    return MethodResult(frames.rotations, p, wall_s, raw, latents, variance, residual)


def case_metrics(result: CaseResult, take: Motion) -> dict:
    """The figures of every method against the truth. Feet are the foot points of
    :mod:`lsopa_cli.body` (found from the hierarchy); skating counts a point within 3 cm of its
    own planted height above the take's ground level, penetration is depth under its floor."""
    sk = take.skeleton
    truth = result.truth_cm
    inner = truth[1:-1]
    a_last = result.case["a_last_frame"]
    setup = result.case["setup_frames"]
    take_feet = motion_foot_points_cm(sk, take.rotations, take.root_positions)
    truth_feet = take_feet[a_last: a_last + len(truth)]
    level, floor = result.ground
    clearance = planted_clearance(take_feet[setup:], level) if take_feet.size else 0.0
    truth_rot = take.rotations[a_last + 1: a_last + 1 + len(inner)]
    fps = result.case["fps"]
    out = {"case": result.case, "methods": {},
           "truth": {"foot_skate_cm": round(metrics.foot_skating(truth_feet, level, clearance=clearance), 6),
                     "penetration_cm": round(metrics.penetration_cm(truth_feet[1:-1], floor), 6)}}
    for name, m in result.methods.items():
        er = metrics.er_per_frame(inner, m.positions_cm)
        span = np.concatenate([truth[:1], m.positions_cm, truth[-1:]])
        feet = motion_foot_points_cm(sk, m.rotations, m.positions_cm[:, 0] / sk.unit_cm)
        feet_span = np.concatenate([truth_feet[:1], feet, truth_feet[-1:]])
        out["methods"][name] = {
            "er_cm": [round(float(v), 6) for v in er],
            "mean_er_cm": round(float(er.mean()), 6),
            "mean_er_rel_cm": round(float(metrics.er_root_relative(inner, m.positions_cm).mean()), 6),
            "mean_rot_err_deg": round(float(metrics.rotation_error_deg(truth_rot, m.rotations).mean()), 6),
            "smoothness": round(metrics.smoothness_ratio(truth, span), 6),
            "mean_er_unfinished_cm": round(float(metrics.er_per_frame(inner, m.unfinished_cm).mean()), 6),
            "foot_skate_cm": round(metrics.foot_skating(feet_span, level, clearance=clearance), 6),
            "penetration_cm": round(metrics.penetration_cm(feet, floor), 6),
            "speed_ratio": round(metrics.speed_ratio(span, truth, fps), 6),
            "npss": round(metrics.npss(inner, m.positions_cm), 6),
            "constraint_residual_max": m.residual_max,
            "max_variance": None if m.variance is None else round(float(m.variance.max()), 6),
            "wall_s": round(m.wall_s, 4),
        }
    return out
