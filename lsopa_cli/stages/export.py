"""Stage 6, export: A as it came in, the decoded transition, then B re-placed -> the output's frames.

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

A pose method's transition (kind = poses) is already frames at A's rate: export puts them
between A and the same placement of B.

Then the frames are finished (finishing.finish_transition: joint limits, ground, feet). export
makes the frames (Frames) and writes nothing: the runner (pipeline) writes them as a BVH, and
evaluation measures them as they are.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..finishing import finish_transition
from ..features import integrate_root, local_rotations, unstandardise
from ..formats.bvh import channels_from_motion
from ..motion_ops import heading
from ..skeleton import Motion, Skeleton
from ..transition.gap import blend_gap, given_gap, transition_frame_count
from ..transition.search import Cut, cut_clips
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
    from scipy.interpolate import CubicSpline   # only a model method decodes: a pose method's blend never loads it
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


@dataclass
class Frames:
    """What export makes, before anything is written: A's channel rows as they came in, the
    transition's K frames (finished when export.feet is on; ``unfinished`` keeps them as the
    method made them) and B re-placed, at A's frame rate on A's skeleton. The BVH writer takes
    ``channel_values()``; evaluation measures the rotations directly."""
    skeleton: Skeleton
    fps: float
    a_values: np.ndarray | None      # [Fa, C] A's channel rows as read (None: made from its rotations)
    a_rotations: np.ndarray          # [Fa, J, 3, 3]
    a_root: np.ndarray               # [Fa, 3]
    rotations: np.ndarray            # [K, J, 3, 3] the transition
    root_positions: np.ndarray       # [K, 3]
    b_rotations: np.ndarray          # [Fb, J, 3, 3] B as placed
    b_root: np.ndarray               # [Fb, 3]
    unfinished: tuple[np.ndarray, np.ndarray]   # the transition's rotations and root before finishing

    @property
    def counts(self) -> dict:
        """Frames of A, of the transition and of B in the output."""
        return {"a": len(self.a_rotations), "transition": len(self.rotations), "b": len(self.b_rotations)}

    def channel_values(self, transition_only: bool = False) -> np.ndarray:
        """The output's channel rows [F, C]: A's as read, then the transition's and B's, each
        angle unwrapped from the row before it (only the transition's with transition_only)."""
        a_values = self.a_values if self.a_values is not None else channels_from_motion(
            self.skeleton, self.a_rotations, self.a_root)
        t_values = channels_from_motion(self.skeleton, self.rotations, self.root_positions,
                                        previous=a_values[-1])
        if transition_only:
            return t_values
        previous = t_values[-1] if len(t_values) else a_values[-1]
        b_values = channels_from_motion(self.skeleton, self.b_rotations, self.b_root, previous=previous)
        return np.concatenate([a_values, t_values, b_values])

    def motion(self) -> Motion:
        """A, the transition and B as one motion (rotations, not channel rows)."""
        return Motion(self.skeleton, np.concatenate([self.a_rotations, self.rotations, self.b_rotations]),
                      np.concatenate([self.a_root, self.root_positions, self.b_root]), self.fps)


def export(clip_a: Clip, clip_b: Clip, init: InitData, transition: Transition, refit: Refit, config: dict,
           place_b: bool = True) -> Frames:
    """The output's frames (config: the export section). B is placed by the root rule of
    transition.gap; with place_b=False (gap filling: A and B cut from one take) it stays where
    it is and the latent path lands on it."""
    seam, feet = config["export"]["seam"], bool(config["export"]["feet"])
    a, b = clip_a.motion, clip_b.motion
    fps = a.fps
    make_gap = blend_gap if place_b else given_gap

    if isinstance(transition, PoseTransition):
        rots, pos = transition.rotations, transition.root_positions
        if transition.exit_frame is not None:          # solve.search moved the exit and the entry
            # (A's channel rows as read are cut with it: slice_motion keeps them)
            a, b = cut_clips(a, b, Cut(int(transition.exit_frame), int(transition.entry_frame), 0.0, 0.0))
        gap = make_gap(a, b, len(rots))
    else:
        n_t = int(refit.n_transition)
        gap = make_gap(a, b, transition_frame_count(n_t, float(init.model_fps), fps))
        rots, pos, _ = decode_transition(init, refit, fps, a.root_positions[-1], float(heading(a.rotations[-1, 0])),
                                         b_position=gap.b_root[0], b_heading=float(heading(gap.b_rotations[0, 0])),
                                         seam=seam, headings=gap.headings)
        rots, pos = rots[1:-1], pos[1:-1]
    unfinished = (rots, pos)
    if feet:
        rots, pos = finish_transition(gap, rots, pos)
    return Frames(a.skeleton, fps, a.channel_values, a.rotations, a.root_positions, rots, pos,
                  gap.b_rotations, gap.b_root, unfinished)
