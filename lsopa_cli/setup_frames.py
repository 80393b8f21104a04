"""Set-up frames at the start of a take: an added T-pose and the frames a converter blends from it
into the take, found from the motion itself.

Some BVH conversions of CMU takes start with frames that are not the take. MotionBuilder-style
files have one T-pose frame, then the take. DAZ-style files have a T-pose frame and then frames
that ease from it into the take: on every DAZ file measured, file frames 1-7 are the take's frames
pulled back toward the T-pose by 0.73-0.85, 0.41-0.51, 0.15-0.20, 0.00, then past the take by
-0.04..-0.08, -0.04..-0.07, -0.02, and from frame 8 on they are the take (the same take's ASF/AMC
recording matches from there, one frame later in the BVH's numbering). The arms, straight out in
the T-pose, swing down over frames 1-4, go a little past the take's pose over 5-7 and settle.

The model. A frame of the take continues smoothly into the frames after it: a quadratic through
the next few frames predicts it within the take's own small extrapolation error. A set-up frame
does not: it lies toward the T-pose (or past the take) by a fraction of the whole distance, far
more than the take's own error. So, frame by frame from the start, each frame's distance from the
backward extrapolation of the frames after it (joint positions relative to the root, in the
root's frame, so that where the body faces does not count) is compared with the same error over
the frames that follow it (its median: what the take's own motion does there). Frame 0 is a
T-pose if it is far off; the frames after it are its ease-in while they stay off; the first frame
that the following frames predict is the first of the take. Everything is a ratio to the take's
own error, so a wrong frame rate in the header (steps twice as large) changes nothing, and only the
first :func:`frames_needed` frames (61) are read.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import filters


@dataclass(frozen=True)
class SetupFrameRule:
    """The constants of :func:`leading_setup_frames`, with the measurements they rest on.

    Ratios are a frame's extrapolation error over the median error of the `floor_frames` frames
    after it. Measured on the eight DAZ files, the MotionBuilder and 3dsMax files and all 28
    ASF/AMC takes of the test data (72,000 frames of real motion).
    """

    # The longest set-up looked for (frames). DAZ set-ups are 8 frames; 30 leaves room for an ease
    # almost four times as long and keeps the rule to the first ~60 frames of a file.
    max_frames: int = 30
    # The take's continuation back to a frame: a least-squares quadratic through the next
    # `fit_frames` frames (0.05 s at 120 fps, over which a joint's path is close to a parabola;
    # six frames average out the capture noise that a three-frame difference amplifies).
    fit_frames: int = 6
    # The take's own error at a frame: the median over the next `floor_frames` frames (0.2 s at
    # 120 fps): local, so a take that moves from its first frame on is measured against its
    # moving start, not against a still stretch later on.
    floor_frames: int = 24
    # Frame 0 is a T-pose and frame 1 the start of an ease-in only if they are this far off. DAZ
    # frame 1: 81-1405 (frame 0: 101-1922); MotionBuilder 01_01's T-pose: over 300; real frames
    # exceed 40 about once in 1,900 (capture glitches), and the step test below must hold too.
    far_ratio: float = 40.0
    # The ease-in goes on while frames stay this far off. Last set-up frame (DAZ frame 7):
    # 16.9-194; first take frame (frame 8): 0.9-1.9; real frames exceed 6 about once in 170.
    # 6 is about the geometric middle of 1.9 and 16.9 (a factor of 3 from either).
    run_ratio: float = 6.0
    # The T-pose frame also jumps: its mean joint move to frame 1 (relative to the root, in the
    # root's frame) is over `jump_ratio` times the median move of the next 24 frames. Old DAZ files
    # 24-230 times, MotionBuilder 158; the validation file indian_07, whose take moves fast from
    # frame 8 on, only 10.4, so the first choice of 10 was lowered to 5 for a margin. Real
    # frames move over 5 times their next 25 frames' median once in 400, and never together
    # with an extrapolation ratio over 40 (72,000 frames).
    jump_ratio: float = 5.0


RULE = SetupFrameRule()


def frames_needed(rule: SetupFrameRule = RULE) -> int:
    """How many leading frames :func:`leading_setup_frames` looks at (it ignores the rest)."""
    return rule.max_frames + rule.fit_frames + rule.floor_frames + 1


def leading_setup_frames(positions_cm: np.ndarray, root_rotations: np.ndarray,
                         rule: SetupFrameRule = RULE) -> int:
    """How many leading frames are an added T-pose and the ease-in after it (0 when the clip
    starts on its motion), from global joint positions [F, J, 3] (cm; joint 0 the root) and the
    root's global rotations [F, 3, 3]."""
    need = frames_needed(rule)
    pos, rot = positions_cm[:need], root_rotations[:need]
    if len(pos) < rule.fit_frames + rule.floor_frames + 2:
        return 0                                            # too short to tell motion from set-up
    pose = np.einsum("fji,fkj->fki", rot, pos - pos[:, :1])[:, 1:]   # root frame, root left out
    error = _extrapolation_error(pose, rule.fit_frames)
    n = min(len(error) - rule.floor_frames, rule.max_frames)
    floor = filters.median(np.lib.stride_tricks.sliding_window_view(error[1:], rule.floor_frames)[:n])
    ratio = error[:n] / np.maximum(floor, 1e-9)
    move = np.linalg.norm(np.diff(pose[:rule.floor_frames + 2], axis=0), axis=2).mean(axis=1)
    if not (ratio[0] > rule.far_ratio and move[0] > rule.jump_ratio * filters.median(move[1:])):
        return 0
    if not ratio[1] > rule.far_ratio:
        return 1                                            # a T-pose, then the take at once
    k = 2
    while k < n and ratio[k] > rule.run_ratio:
        k += 1
    if k >= n:
        return 1                                            # never settled: motion, not an ease-in
    return k


def _extrapolation_error(pose: np.ndarray, fit_frames: int) -> np.ndarray:
    """Per frame k, the RMS over joints of the distance (cm) between pose[k] and the quadratic
    least-squares fit through pose[k+1 .. k+fit_frames] evaluated at k: [F - fit_frames]."""
    t = np.arange(1, fit_frames + 1, dtype=float)
    design = np.stack([np.ones_like(t), t, t * t], axis=1)
    weights = np.linalg.pinv(design)[0]                     # the fit's value at t = 0
    m = len(pose) - fit_frames
    predicted = sum(w * pose[1 + i: 1 + i + m] for i, w in enumerate(weights))
    return np.sqrt((np.linalg.norm(pose[:m] - predicted, axis=2) ** 2).mean(axis=1))
