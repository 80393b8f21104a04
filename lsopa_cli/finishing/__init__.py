"""Finishing applied to every transition method's output: joint limits, ground, feet.

* :mod:`.contacts` finds the legs of any skeleton by its hierarchy and detects foot plants;
* :mod:`.ik` is an analytic two-bone (thigh + shin) IK working on local rotation matrices;
* :mod:`.limits` keeps each joint's rotation within the range the clips use next to the gap;
* :mod:`.ground` lowers a floating root so the lowest foot stands at the clips' level;
* :mod:`.footlock` keeps planted feet still across a transition, lands B's planted feet where B
  needs them and keeps every foot above the ground.

All functions are pure numpy/scipy on the arrays of :mod:`lsopa_cli.skeleton` (+Y up).
"""

import numpy as np

from .contacts import Leg, detect_contacts, detect_point_contacts, foot_points, ground_level, legs, motion_foot_points_cm
from .footlock import lock_feet
from .ground import ground_root
from .limits import clamp_to_clips
from .ik import set_global_rotation, solve_leg, two_bone_ik

__all__ = [
    "Leg", "legs", "foot_points", "ground_level", "detect_contacts", "detect_point_contacts",
    "two_bone_ik", "solve_leg", "set_global_rotation", "lock_feet", "ground_root", "clamp_to_clips",
    "finish_transition",
]


CONTEXT_S = 1.0   # how much of A's end and B's start the contact detection sees


def finish_transition(gap, rotations: np.ndarray, root: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The K transition frames' local rotations [K, J, 3, 3] and root positions [K, 3], finished:
    joints kept within the clips' range (:func:`clamp_to_clips`), the root's height following
    the legs (:func:`ground_root`), planted feet held, B's planted feet landed, no foot point
    under A's ground. `gap` is the lsopa_cli.transition.gap.Gap the
    frames fill (A's frames and B's are not changed)."""
    n = int(round(CONTEXT_S * gap.fps))
    a_rot, a_root = gap.a_rotations[-n:], gap.a_root[-n:]
    b_rot, b_root = gap.b_rotations[:n], gap.b_root[:n]
    span_rot = np.concatenate([a_rot, rotations, b_rot])
    span_root = np.concatenate([a_root, root, b_root])
    # The floor of the points the foot lock moves (ankle and toe points, a toe End Site
    # included), which can lie under the foot joints that transition.gap.ground_height sees.
    ground_cm = float(motion_foot_points_cm(gap.skeleton, gap.a_rotations, gap.a_root)[..., 1].min())
    t0, t1 = len(a_rot), len(a_rot) + len(rotations)
    span_rot = clamp_to_clips(span_rot, t0, t1, gap.fps)
    span_root = ground_root(gap.skeleton, span_rot, span_root, gap.fps, t0, t1)
    span_rot = lock_feet(gap.skeleton, span_rot, span_root, gap.fps, t0, t1, ground_cm)
    return span_rot[t0:t1], span_root[t0:t1]
