"""Constructed legs and motions for the finishing tests: a two-legged skeleton whose feet lift by
hip and knee flexion, and a glide-and-step scene."""

import numpy as np
from scipy.spatial.transform import Rotation

from lsopa_cli.body import foot_points, legs
from lsopa_cli.skeleton import Skeleton, global_transforms

FPS = 120.0


def skeleton():
    names = ["Hips", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
             "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase", "Spine", "Head"]
    parents = np.array([-1, 0, 1, 2, 3, 0, 5, 6, 7, 0, 9])
    offsets = np.array([[0, 0, 0], [10, -5, 0], [0, -42, 0], [0, -42, 0], [0, -6, 12],
                        [-10, -5, 0], [0, -42, 0], [0, -42, 0], [0, -6, 12], [0, 10, 0], [0, 50, 0]], float)
    channels = [("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")] + \
        [("Zrotation", "Xrotation", "Yrotation")] * 10
    ends = {4: np.array([0, 0, 5.0]), 8: np.array([0, 0, 5.0]), 10: np.array([0, 10, 0.0])}
    return Skeleton(names, parents, offsets, channels, ends, 1.0)


def pose(n, left_lift_deg, right_lift_deg=None):
    """Local rotations [n, J, 3, 3]: both knees bent 30 degrees with the feet level; each leg's
    hip flexes forward by its extra angle (per frame) and the knee folds twice that, lifting the
    foot while keeping it level."""
    rot = np.broadcast_to(np.eye(3), (n, 11, 3, 3)).copy()
    right_lift_deg = np.zeros(n) if right_lift_deg is None else right_lift_deg
    for hip, extra in ((1, left_lift_deg), (5, right_lift_deg)):
        a = np.radians(15.0 + np.asarray(extra, dtype=float))
        rot[:, hip] = Rotation.from_rotvec(np.outer(-a, [1, 0, 0])).as_matrix()
        rot[:, hip + 1] = Rotation.from_rotvec(np.outer(2 * a, [1, 0, 0])).as_matrix()
        rot[:, hip + 2] = Rotation.from_rotvec(np.outer(-a, [1, 0, 0])).as_matrix()
    return rot


def root_height(sk):
    """Root height that puts the level toes of an unlifted leg 1 cm above the ground (y = 0)."""
    p = global_transforms(sk, pose(1, np.zeros(1)), np.zeros((1, 3)))[1]
    return 1.0 - p[0, 4, 1]


def points(sk, rot, root):
    """[F, 2 legs, (ankle, toe), 3] foot points (cm; this skeleton's unit is 1 cm)."""
    g_rot, g_pos = global_transforms(sk, rot, root)
    return foot_points(sk, g_rot, g_pos, legs(sk))


def glide_scene(distance=20.0, n=100, t0=30, t1=70):
    """A's 30 frames: standing still, both feet planted. The transition [30, 70): the root glides
    `distance` cm forward at a constant speed, dragging both feet with it (the skating to fix).
    B's 30 frames: standing still `distance` cm further on, both feet planted."""
    sk = skeleton()
    k = np.arange(n)
    rot = pose(n, np.zeros(n))
    root = np.zeros((n, 3))
    root[:, 1] = root_height(sk)
    root[:, 2] = distance * np.clip((k - t0 + 1) / (t1 - t0 + 1), 0, 1)
    return sk, rot, root, t0, t1
