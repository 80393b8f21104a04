"""--frames auto: how long a transition must be to cover what lies between A's exit and B's entry.

Three durations, each what one part of the change needs at the clips' own pace; the
transition lasts the longest, clipped to [min_s, max_s] (``LengthParams``):

* pose:  T_pose = peak_over_mean * d / v. d is the pose distance between A's last and B's first
  frame (transition.matching.pose_distance: RMS over joints after the 2-D alignment, heights
  above each clip's ground, so a crouch against a stand counts), v the clips' own joint speed
  (RMS over joints and over A's last and B's first speed_window_s, joints relative to the root's
  planar position so that walking on does not count as moving the pose; at least
  min_joint_speed_cm_s). A transition that eases in and out moves fastest in its middle at
  peak_over_mean times its mean speed; this makes that peak the clips' speed.
* speed: T_speed = |v_A - v_B| / accel_cm_s2, the change of the root's planar velocity in the
  body's heading frame (a walk into a stand, a run into a backward walk).
* turn:  T_turn = the angle between the directions A and B travel in (body frame, only when both
  move faster than moving_cm_s) / turn_rate_deg_s.

The length is then rounded to model frames: N' = round(T * model_fps) - 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..body import motion_feet
from ..skeleton import Motion, global_transforms
from .gap import _end_rates
from .matching import pose_distance


@dataclass(frozen=True)
class LengthParams:
    # The bounds: under 0.3 s a change of pose reads as a pop, over 3 s as a pause.
    min_s: float = 0.3
    max_s: float = 3.0
    # The clips' own pace is measured over their last/first half second: about one step, so a
    # walk's speed is its gait's, not one frame's.
    speed_window_s: float = 0.5
    # The smoothstep's peak slope is 1.5 times its mean.
    peak_over_mean: float = 1.5
    # A still clip (a stand) would make any small change of pose take forever: a deliberate
    # movement of the whole body is at least this fast (RMS over joints).
    min_joint_speed_cm_s: float = 20.0
    # How fast a person changes the speed they travel at: walking (140 cm/s) starts or stops in
    # about a second.
    accel_cm_s2: float = 150.0
    # How fast a person changes the direction they travel in: a brisk about-turn takes a second.
    turn_rate_deg_s: float = 180.0
    # Below this the root is not travelling (the heading of a standing figure's drift means nothing).
    moving_cm_s: float = 20.0


LENGTH = LengthParams()


def _frames_cm(motion: Motion, frames: slice):
    """Global joint positions [F, J, 3] of the frames, cm, heights above the clip's ground (the
    level its feet stand at, as the blend places B)."""
    sk = motion.skeleton
    p = global_transforms(sk, motion.rotations[frames], motion.root_positions[frames])[1] * sk.unit_cm
    p[..., 1] -= motion_feet(sk, motion.rotations, motion.root_positions, motion.fps).ground.level_cm
    return p


def _joint_speed(p, fps):
    rel = p.copy()
    rel[..., [0, 2]] -= p[:, :1, [0, 2]]
    if len(rel) < 2:
        return 0.0
    v = np.diff(rel, axis=0) * fps
    return float(np.sqrt((v ** 2).sum(-1).mean()))


def auto_seconds(a: Motion, b: Motion, params: LengthParams = LENGTH):
    """(seconds, {pose_s, speed_s, turn_s}) of the transition from A's last frame to B's first
    (B at A's frame rate)."""
    fps = a.fps
    n = max(2, int(round(params.speed_window_s * fps)) + 1)
    pa, pb = _frames_cm(a, slice(max(0, a.n_frames - n), a.n_frames)), _frames_cm(b, slice(0, n))
    d = float(pose_distance(pa[-1:], pb[:1])[0, 0])
    v = max(0.5 * (_joint_speed(pa, fps) + _joint_speed(pb, fps)), params.min_joint_speed_cm_s)
    pose_s = params.peak_over_mean * d / v
    va = _end_rates(a.rotations, a.root_positions, fps, at_end=True)[0] * fps * a.skeleton.unit_cm
    vb = _end_rates(b.rotations, b.root_positions, fps, at_end=False)[0] * fps * b.skeleton.unit_cm
    speed_s = float(np.linalg.norm(va - vb)) / params.accel_cm_s2
    turn_s = 0.0
    sa, sb = np.linalg.norm(va), np.linalg.norm(vb)
    if min(sa, sb) > params.moving_cm_s:
        angle = np.degrees(np.arccos(np.clip(va @ vb / (sa * sb), -1.0, 1.0)))
        turn_s = float(angle) / params.turn_rate_deg_s
    seconds = float(np.clip(max(pose_s, speed_s, turn_s), params.min_s, params.max_s))
    return seconds, {"pose_s": pose_s, "speed_s": speed_s, "turn_s": turn_s}


def model_frames(seconds: float, model_fps: float) -> int:
    """N' for a transition of `seconds` (A's last to B's first frame is N' + 1 model steps)."""
    return max(1, int(round(seconds * model_fps)) - 1)
