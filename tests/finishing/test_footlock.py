"""Foot locking across a transition, on constructed sliding-foot motions (and one real walk)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lsopa_cli.finishing.contacts import foot_points, legs
from lsopa_cli.finishing.footlock import MAX_BLEND_SPEED_CM_S, lock_feet
from lsopa_cli.skeleton import Skeleton, global_transforms

FPS = 120.0
BOUND = MAX_BLEND_SPEED_CM_S / FPS          # cm per frame a blend may add to a foot's motion


def _skeleton():
    names = ["Hips", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
             "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase", "Spine", "Head"]
    parents = np.array([-1, 0, 1, 2, 3, 0, 5, 6, 7, 0, 9])
    offsets = np.array([[0, 0, 0], [10, -5, 0], [0, -42, 0], [0, -42, 0], [0, -6, 12],
                        [-10, -5, 0], [0, -42, 0], [0, -42, 0], [0, -6, 12], [0, 10, 0], [0, 50, 0]], float)
    channels = [("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")] + \
        [("Zrotation", "Xrotation", "Yrotation")] * 10
    ends = {4: np.array([0, 0, 5.0]), 8: np.array([0, 0, 5.0]), 10: np.array([0, 10, 0.0])}
    return Skeleton(names, parents, offsets, channels, ends, 1.0)


def _pose(n, left_lift_deg, right_lift_deg=None):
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


def _root_height(sk):
    """Root height that puts the level toes of an unlifted leg 1 cm above the ground (y = 0)."""
    p = global_transforms(sk, _pose(1, np.zeros(1)), np.zeros((1, 3)))[1]
    return 1.0 - p[0, 4, 1]


def _points(sk, rot, root):
    g_rot, g_pos = global_transforms(sk, rot, root)
    return foot_points(sk, g_rot, g_pos, legs(sk))          # [F, 2 legs, (ankle, toe), 3], cm


def _scene_step():
    """A's 30 frames: standing still, both feet planted. The decoded transition [30, 70): the
    root glides 20 cm forward at a constant 0.49 cm a frame, dragging both feet with it (the
    skating to fix), and the left foot steps (lifted over frames 35-59). B's 30 frames: standing
    still 20 cm further on, both feet planted."""
    sk = _skeleton()
    n, t0, t1 = 100, 30, 70
    k = np.arange(n)
    lift = np.where((k >= 35) & (k < 60), np.sin(np.pi * (k - 35) / 25) ** 2, 0.0) * 35.0
    rot = _pose(n, lift)
    root = np.zeros((n, 3))
    root[:, 1] = _root_height(sk)
    root[:, 2] = 20.0 * np.clip((k - t0 + 1) / (t1 - t0 + 1), 0, 1)
    return sk, rot, root, t0, t1


def _no_pop(before, after, bound):
    """No foot point moves, from one frame to the next, more than its decoded motion does plus
    the blend bound: a lock never takes hold or lets go with a pop (while it holds, the point
    does not move at all)."""
    moved = np.linalg.norm(np.diff(after, axis=0), axis=-1)
    decoded = np.linalg.norm(np.diff(before, axis=0), axis=-1)
    assert (moved <= decoded + bound + 1e-6).all()


def _step_checks(sk, rot, root, out, t0, t1):
    before, after = _points(sk, rot, root), _points(sk, out, root)
    _no_pop(before, after, BOUND)
    return before, after


def _step_scene_checks(sk, rot, root, out, t0, t1):
    """The step scene: the left foot (leg 0) follows its decoded step with no pop. The right foot
    (leg 1), dragged 20 cm by the decoded motion and never lifted, steps instead: planted on A's
    spot while the left foot is up (still 16 cm up on frame 54), a swing once it comes down,
    planted on B's spot, and a smooth swing."""
    before, after = _points(sk, rot, root), _points(sk, out, root)
    _no_pop(before[:, :1], after[:, :1], BOUND)
    right = after[:, 1, 0]                                   # the right ankle
    assert np.linalg.norm(right[t0:55] - before[t0 - 1, 1, 0], axis=1).max() < 0.1
    assert np.linalg.norm(right[t1 - 1] - before[t1, 1, 0]) < 0.1
    assert right[55:t1, 1].max() - right[t0 - 1, 1] > 2.5   # it lifts
    assert np.abs(np.diff(right[t0 - 1:t1 + 1], n=2, axis=0)).max() < 2.0   # no jerk
    return before, after


def test_step_a_plant_held_b_plant_landed_no_pop():
    sk, rot, root, t0, t1 = _scene_step()
    rot_in, root_in = rot.copy(), root.copy()
    out = lock_feet(sk, rot, root, FPS, t0, t1, 0.0)
    assert np.array_equal(rot, rot_in) and np.array_equal(root, root_in)     # inputs untouched
    assert np.array_equal(out[:t0], rot[:t0]) and np.array_equal(out[t1:], rot[t1:])
    before, after = _step_scene_checks(sk, rot, root, out, t0, t1)
    left_toe_a = before[t0 - 1, 0, 1]          # where A leaves the left foot
    left_toe_b = before[t1, 0, 1]              # where B needs it
    # Before the step starts (frames 30-34) the decoded foot skates up to 2.5 cm; locked, it
    # stays on A's spot.
    assert np.linalg.norm(before[t0 + 4, 0, 1] - left_toe_a) > 2.0
    assert np.linalg.norm(after[t0:t0 + 5, 0, 1] - left_toe_a, axis=1).max() < 0.1
    # After landing (frames 62-69) the decoded foot is still up to 4 cm short of B's spot;
    # locked, it is on it.
    assert np.linalg.norm(before[62, 0, 1] - left_toe_b) > 3.0
    assert np.linalg.norm(after[62:t1, 0, 1] - left_toe_b, axis=1).max() < 0.1
    # The step itself still happens: the foot lifts as high as decoded.
    assert after[40:60, 0, 1, 1].max() == pytest.approx(before[40:60, 0, 1, 1].max(), abs=0.5)
    # Nothing under the ground (y = 0) on any frame.
    assert after[..., 1].min() >= -1e-9


def test_lock_release_is_smooth_where_a_pop_would_be_large():
    sk, rot, root, t0, t1 = _scene_step()
    out, info = lock_feet(sk, rot, root, FPS, t0, t1, 0.0, return_info=True)
    before, after = _step_scene_checks(sk, rot, root, out, t0, t1)
    a_lock = [lk for lk in info["locks"] if lk.leg == 0 and lk.kind == "a"]
    assert len(a_lock) == 1 and a_lock[0].end > t0
    e = a_lock[0].end
    # When the lock lets go, the foot is several cm from where the decoded motion has it:
    # dropping that at once would be a pop; the foot instead moves at most its decoded step
    # plus the blend bound per frame.
    assert np.linalg.norm(after[e - 1, 0, 1] - before[e - 1, 0, 1]) > 2.0
    moved = np.linalg.norm(np.diff(after[e - 1:e + 20, 0], axis=0), axis=-1)
    decoded = np.linalg.norm(np.diff(before[e - 1:e + 20, 0], axis=0), axis=-1)
    assert (moved <= decoded + BOUND + 1e-6).all()


def _scene_inner():
    """The left foot is up in A's and B's frames and comes down inside the transition (frames
    45-75), while the whole body glides forward at 8 cm/s: a slow skate, still a contact."""
    sk = _skeleton()
    n, t0, t1 = 120, 30, 90
    k = np.arange(n).astype(float)
    down = np.clip((k - 38) / 7, 0, 1) * np.clip((82 - k) / 7, 0, 1)
    lift = 35.0 * (1 - down * down * (3 - 2 * down))
    rot = _pose(n, lift)
    root = np.zeros((n, 3))
    root[:, 1] = _root_height(sk)
    root[:, 2] = 8.0 * k / FPS
    return sk, rot, root, t0, t1


def test_inner_contact_locked_in_place():
    sk, rot, root, t0, t1 = _scene_inner()
    out = lock_feet(sk, rot, root, FPS, t0, t1, 0.0)
    assert np.array_equal(out[:t0], rot[:t0]) and np.array_equal(out[t1:], rot[t1:])
    before, after = _step_checks(sk, rot, root, out, t0, t1)
    assert before[:t0, 0, 1, 1].min() > 15 and before[t1:, 0, 1, 1].min() > 15     # up in A and B
    assert np.linalg.norm(before[70, 0, 1] - before[50, 0, 1]) > 1.3                # skates 1.33 cm
    assert np.linalg.norm(after[50:71, 0, 1] - after[50, 0, 1], axis=1).max() < 0.1
    np.testing.assert_allclose(after[50:71, 0, 1, 1], 1.0, atol=0.1)     # on the ground, as planted
    assert after[..., 1].min() >= -1e-9


def test_ground_raised_minimally_and_only_where_needed():
    # No contacts anywhere (nothing is ever slow enough), and the decoded body sinks up to 6 cm
    # in the middle of the transition: the feet must be lifted back to the ground, no higher.
    sk = _skeleton()
    n, t0, t1 = 60, 20, 40
    k = np.arange(n)
    rot = _pose(n, np.zeros(n))
    root = np.zeros((n, 3))
    root[:, 1] = _root_height(sk) - 6.0 * np.sin(np.pi * np.clip((k - t0 + 1) / (t1 - t0 + 1), 0, 1))
    root[5, 1] -= 3.0       # a real frame of A under the ground: A's frames are not ours to fix
    out = lock_feet(sk, rot, root, FPS, t0, t1, 0.0, contact_kwargs={"speed_on_cm_s": -1.0})
    before, after = _points(sk, rot, root), _points(sk, out, root)
    lowest_before = before[..., 1].min(axis=(1, 2))        # per frame, the toes (1 cm when planted)
    lowest_after = after[..., 1].min(axis=(1, 2))
    sunk = lowest_before < 0
    sunk[:t0] = sunk[t1:] = False
    assert sunk.sum() >= 10 and lowest_before[5] < -1
    np.testing.assert_allclose(lowest_after[sunk], 0.0, atol=1e-6)      # on the ground, not above
    assert lowest_after[t0:t1].min() >= -1e-9
    assert np.array_equal(out[~sunk], rot[~sunk])      # A, B and the frames above ground: as they were
    # The foot is only raised: its horizontal position and orientation stay the decoded ones.
    np.testing.assert_allclose(after[..., [0, 2]], before[..., [0, 2]], atol=1e-6)


def test_no_legs_or_empty_transition_leaves_motion_alone():
    names = ["root", "a", "b"]
    sk = Skeleton(names, np.array([-1, 0, 1]), np.array([[0, 0, 0], [10, 0, 0], [10, 0, 0]], float),
                  [("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"),
                   ("Zrotation", "Xrotation", "Yrotation"), ("Zrotation", "Xrotation", "Yrotation")])
    rot = Rotation.from_rotvec(np.random.default_rng(0).normal(size=(10, 3, 3))).as_matrix()
    root = np.zeros((10, 3))
    assert np.array_equal(lock_feet(sk, rot, root, FPS, 3, 7, 0.0), rot)
    sk2, rot2, root2, _, _ = _scene_step()
    assert np.array_equal(lock_feet(sk2, rot2, root2, FPS, 30, 30, 0.0), rot2)


def test_real_walk_gap_filled_by_slerp(cmu):
    # 02_01 with 63 frames cut and filled by slerp (what a crude transition does): A's and B's
    # frames stay as they were, every lock holds its point, no pop, nothing under the ground.
    from scipy.spatial.transform import Slerp

    from lsopa_cli.finishing.contacts import ground_level
    from lsopa_cli.stages.ingest import read_clip
    motion = read_clip(str(cmu / "02" / "02_01.amc"))[0]
    sk = motion.skeleton
    s0, t0, t1, s1 = 41, 60, 123, 183                 # take frames 41..182: A 41-100, B 164-223
    rot = motion.rotations[s0:s1].copy()
    root = motion.root_positions[s0:s1].copy()
    x = np.arange(1, t1 - t0 + 1) / (t1 - t0 + 1)
    for j in range(sk.n_joints):
        rot[t0:t1, j] = Slerp([0, 1], Rotation.from_matrix(rot[[t0 - 1, t1], j]))(x).as_matrix()
    root[t0:t1] = root[t0 - 1] + x[:, None] * (root[t1] - root[t0 - 1])
    whole = _real_points(sk, motion.rotations, motion.root_positions)
    ground = ground_level(whole.reshape(len(whole), -1, 3), None)
    out, info = lock_feet(sk, rot, root, motion.fps, t0, t1, ground, return_info=True)
    assert np.array_equal(out[:t0], rot[:t0]) and np.array_equal(out[t1:], rot[t1:])
    before, after = _real_points(sk, rot, root), _real_points(sk, out, root)
    assert {lk.kind for lk in info["locks"]} >= {"a", "b"}
    for lk in info["locks"]:
        held = after[lk.start:lk.end, lk.leg, lk.point]
        # Horizontally on the lock position, and never below it.
        np.testing.assert_allclose(held[:, [0, 2]], lk.position[:, [0, 2]], atol=0.1)
        assert (held[:, 1] >= lk.position[:, 1] - 0.1).all()
    _no_pop(before, after, MAX_BLEND_SPEED_CM_S / motion.fps)
    floor = min(ground, before[[t0 - 1, t1], ..., 1].min())
    assert after[t0:t1, ..., 1].min() >= floor - 1e-6


def _real_points(sk, rot, root):
    g_rot, g_pos = global_transforms(sk, rot, root)
    return foot_points(sk, g_rot, g_pos, legs(sk)) * sk.unit_cm


def test_a_step_rises_and_lands_straight_over_its_lowest_centimetres():
    from lsopa_cli.finishing.footlock import STEP_STRAIGHT_CM, _step

    pa, pb = np.array([0.0, 1.0, 0.0]), np.array([40.0, 1.0, 10.0])
    pos = _step(pa, pb, 0, 60, 10.0, 50.0)
    lifted = pos[:, 1] - 1.0
    moved = np.linalg.norm(pos[:, [0, 2]] - pa[[0, 2]], axis=1)
    left = np.linalg.norm(pos[:, [0, 2]] - pb[[0, 2]], axis=1)
    assert lifted.max() > 6.0 and np.allclose(pos[-1], pb)
    rising = np.arange(60) < 30
    # While the foot is under STEP_STRAIGHT_CM it is either still on A's spot or already on B's.
    low = lifted < STEP_STRAIGHT_CM - 1e-9
    assert np.all(moved[low & rising] < 1e-9)
    assert np.all(left[low & ~rising] < 1e-9)


def test_a_contact_starting_on_bs_second_frame_is_a_plant_on_its_first():
    from lsopa_cli.finishing.footlock import PLANT_EDGE_S, _edge_plants

    contacts = np.zeros((40, 2, 2), dtype=bool)
    contacts[1:, 0, 1] = True                      # left toe lands on B's second frame
    contacts[int(PLANT_EDGE_S * FPS) + 2:, 1, 0] = True   # right ankle lands later: not a plant
    plants = _edge_plants(contacts, FPS, last=False)
    assert plants[0, 1] and not plants[0, 0] and not plants[1].any()
    a = contacts[::-1]                            # the same, at A's end
    assert np.array_equal(_edge_plants(a, FPS, last=True), plants)


def test_a_swing_lasts_a_steps_time_not_the_whole_run():
    from lsopa_cli.finishing.footlock import STEP_SWING_S, _step_windows

    n, t0, t1 = 400, 50, 350
    low = np.ones((n, 2, 2), dtype=bool)          # both feet stay low: the other foot is down all along
    pts = np.zeros((n, 2, 2, 3))
    pts[t1:, 0, :, 0] = 20.0                       # the left foot's B plant is 20 cm on
    plants = np.ones((2, 2), dtype=bool)
    windows = _step_windows(plants, plants, [1, 1], low, pts, t0, t1, FPS)
    assert set(windows) == {0}
    start, end = windows[0]
    assert end - start == pytest.approx(STEP_SWING_S * FPS)
    assert start - t0 == pytest.approx(t1 - end)   # in the middle of the run


def test_a_gliding_foot_is_lifted_fully_however_short_the_glide_and_rises_smoothly():
    from lsopa_cli.finishing.footlock import SKIM_CM, SKIM_RISE_S, _skim_lift

    n, t0, t1 = 200, 20, 180
    target = np.zeros((n, 3))
    target[:, 1] = 5.0
    target[100:106, 0] = np.arange(6) * 1.0        # 6 frames gliding 120 cm/s at ankle height 5
    target[106:, 0] = 5.0
    rel = np.zeros((n, 2, 3))
    rel[:, 1] = [0.0, -4.0, 8.0]                   # the toe point 4 cm under the ankle: 1 cm up
    lift = _skim_lift(target, rel, np.zeros(2), [], t0, t1, FPS)
    assert np.allclose(lift[101:106], SKIM_CM)
    rise = SKIM_RISE_S * FPS
    steps = np.abs(np.diff(lift))
    assert steps.max() <= 1.5 * SKIM_CM / rise + 1e-9     # a smoothstep's steepest slope
    first = np.flatnonzero(lift > 0)[0]
    assert lift[first] < 0.05 * SKIM_CM                     # starts gently, no jump
    assert lift[:t0].max() == 0.0 and lift[t1:].max() == 0.0


def test_a_foot_rocked_back_onto_its_heel_is_held_by_its_heel():
    from lsopa_cli.finishing.footlock import TOE_RAISED_CM, _plant_point

    both = np.array([True, True])
    assert _plant_point(both, np.array([1.0, 1.0])) == 1                      # flat: the ball
    assert _plant_point(both, np.array([0.5, 0.5 + TOE_RAISED_CM + 0.1])) == 0  # toe up: the heel
    assert _plant_point(np.array([False, True]), np.array([0.0, 5.0])) == 1   # only the toe down
    assert _plant_point(np.array([True, False]), np.array([0.0, 0.0])) == 0
