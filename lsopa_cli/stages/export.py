"""Stage 6, export: A as it came in, the decoded transition, then B re-placed -> BVH channel rows.

How the transition is made into frames at A's frame rate (docs/method.md section 5):

1. The latent path [a, x'_1..x'_N', b] of the refitted model (model frames 0..N'+1) is
   interpolated in time with a cubic spline and decoded by the refitted pose map at every output
   frame between A's last frame (s = 0) and B's first (s = 1).
2. The decoded features are corrected for what the GP mean misses of A's last and B's first real
   frame (the GP smooths its training data: without this the first transition frame would jump
   away from A, the last from B). `seam: linear` blends the two misses linearly; `seam:
   velocity` (default) uses a cubic Hermite correction that also matches the real motion's
   rate of change at both ends, so the transition leaves A and enters B at the clips' speed.
3. The root is integrated from A's last frame (planar velocity and yaw rate, trapezoidal).
4. B is placed by the root rule of transition.gap (planar velocity carried from A's exit and
   blended to B's entry, turning that fades out), and what the integrated root misses of B's
   placed first frame (position, height and heading) is spread over the transition, so the root
   lands on B.

A pose method's transition (kind = poses) is already frames at A's rate: export writes them
between A and the same placement of B.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from ..errors import InputError
from ..finishing import finish_transition
from ..features import integrate_root, local_rotations, unstandardise
from ..formats.bvh import channels_from_motion
from ..motion_ops import heading
from ..skeleton import Motion
from ..transition.gap import blend_gap, transition_frame_count
from ..stage_data import Clip, InitData, PoseTransition, Refit, Transition


def seam_correction(s: np.ndarray, decoded: np.ndarray, end_a: np.ndarray, end_b: np.ndarray,
                    rate_a: np.ndarray | None = None, rate_b: np.ndarray | None = None) -> np.ndarray:
    """What to add to decoded rows [K+2, D] (at s = 0..1) so they start on end_a and end on end_b.

    Without rates: the two misses, blended linearly. With rates (d/ds of the real motion at A's
    end and B's start): a cubic Hermite correction that also matches those rates, so the
    transition leaves A and enters B at the clips' own speed instead of the GP's.
    """
    miss_a, miss_b = end_a - decoded[0], end_b - decoded[-1]
    w = s[:, None]
    if rate_a is None:
        return (1 - w) * miss_a + w * miss_b
    ds = s[1] - s[0]
    slip_a = rate_a - (decoded[1] - decoded[0]) / ds
    slip_b = rate_b - (decoded[-1] - decoded[-2]) / ds
    h00, h10, h01, h11 = 2 * w**3 - 3 * w**2 + 1, w**3 - 2 * w**2 + w, -2 * w**3 + 3 * w**2, w**3 - w**2
    return h00 * miss_a + h10 * slip_a + h01 * miss_b + h11 * slip_b


def decode_transition(init: InitData, refit: Refit, fps: float, start_position, start_heading,
                      b_position=None, b_heading=None, seam: str = "linear", headings=None):
    """Local rotations [K+2, J, 3, 3], root positions [K+2, 3] and headings [K+2] from A's last
    frame (index 0) to B's first (index K+1) at `fps`, decoded by the refitted model (not
    skipped). With b_position/b_heading given (fixed placement) the root arrives exactly there.
    With `headings` [K+2] (a blend's root rule, Gap.headings) the body turns along them rather
    than along the decoded yaw rate, which nothing bounds: far from the data the GP's yaw rate
    drifts, and 4 s transitions of the lsopa method turned 130-760 degrees where the clips needed
    under 45; the decoded planar velocity is turned by them."""
    spec = init.spec
    n_a, n_t = int(refit.n_a), int(refit.n_transition)
    path = refit.model.X[n_a - 1: n_a + n_t + 1]
    k = transition_frame_count(n_t, float(init.model_fps), fps)
    if k == 0:
        raise InputError(f"{n_t} transition frame(s) at {init.model_fps:g} fps make no frame at "
                         f"{fps:g} fps; raise solve.frames")
    s = np.arange(k + 2) / (k + 1)
    latents = CubicSpline(np.arange(n_t + 2), path, axis=0)(s * (n_t + 1))
    raw = unstandardise(refit.model.gpdm().predict(latents), spec)
    real = init.raw
    rates = (None, None)
    if seam == "velocity":
        # One model frame is 1/(N'+1) of s.
        rates = ((real[n_a - 1] - real[n_a - 2]) * (n_t + 1), (real[n_a + 1] - real[n_a]) * (n_t + 1))
    raw += seam_correction(s, raw, real[n_a - 1], real[n_a], *rates)
    pos, psi = integrate_root(raw, 1.0 / fps, np.asarray(start_position, float), float(start_heading), headings)
    if b_position is not None:
        # Fixed placement: spread what the integration misses of B's placed root over the
        # frames, its height included (B re-placed on A's ground stands higher or lower than
        # the height the model learnt from B's own file, which the decoded root ends on).
        miss_pos = np.asarray(b_position, float) - pos[-1]
        pos += s[:, None] * miss_pos
        miss_psi = np.angle(np.exp(1j * (b_heading - psi[-1])))
        psi = psi + s * miss_psi
    return local_rotations(raw, spec.reference, psi), pos, psi


def export(clip_a: Clip, clip_b: Clip, init: InitData, transition: Transition, refit: Refit,
           transition_only: bool = False, seam: str = "velocity", feet: bool = True):
    """(skeleton, channel rows [F, C], fps, frame counts {a, transition, b}) for the output BVH."""
    a, b = clip_a.motion, clip_b.motion
    fps = a.fps
    a_values = a.channel_values if a.channel_values is not None else channels_from_motion(
        a.skeleton, a.rotations, a.root_positions)

    if isinstance(transition, PoseTransition):
        rots, pos = transition.rotations, transition.root_positions
        gap = blend_gap(a, b, len(rots))
    else:
        n_t = int(refit.n_transition)
        gap = blend_gap(a, b, transition_frame_count(n_t, float(init.model_fps), fps))
        rots, pos, _ = decode_transition(init, refit, fps, a.root_positions[-1], float(heading(a.rotations[-1, 0])),
                                         b_position=gap.b_root[0], b_heading=float(heading(gap.b_rotations[0, 0])),
                                         seam=seam, headings=gap.headings)
        rots, pos = rots[1:-1], pos[1:-1]
    if feet:
        rots, pos = finish_transition(gap, rots, pos)
    b_rot, b_pos = gap.b_rotations, gap.b_root

    trans_motion = Motion(a.skeleton, rots, pos, fps)
    t_values = channels_from_motion(a.skeleton, trans_motion.rotations, trans_motion.root_positions,
                                    previous=a_values[-1])
    counts = {"a": a.n_frames, "transition": trans_motion.n_frames, "b": len(b_rot)}
    if transition_only:
        return a.skeleton, t_values, fps, {"a": 0, "transition": trans_motion.n_frames, "b": 0}
    previous = t_values[-1] if len(t_values) else a_values[-1]
    b_values = channels_from_motion(a.skeleton, b_rot, b_pos, previous=previous)
    return a.skeleton, np.concatenate([a_values, t_values, b_values]), fps, counts
