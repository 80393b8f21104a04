"""Legs found by hierarchy, ground level, foot contacts (constructed motions and real CMU walks)."""

from dataclasses import replace

import numpy as np
import pytest

from lsopa_cli.body import (
    ContactParams,
    Leg, clean_runs, detect_contacts, detect_point_contacts, ground_level, legs, motion_foot_points_cm,
    planted_clearance,
)
from lsopa_cli.skeleton import Skeleton, global_transforms

FPS = 120.0


def _skeleton(names, parents, offsets, end_sites=None, unit_cm=1.0):
    n = len(names)
    channels = [("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")] + \
        [("Zrotation", "Xrotation", "Yrotation")] * (n - 1)
    return Skeleton(list(names), np.array(parents), np.array(offsets, dtype=float), channels,
                    end_sites or {}, unit_cm)


def _runs(mask):
    m = np.concatenate([[0], mask.astype(int), [0]])
    d = np.diff(m)
    return list(zip(np.flatnonzero(d == 1).tolist(), np.flatnonzero(d == -1).tolist()))


# --- legs ---------------------------------------------------------------------------------------

def test_legs_motionbuilder_style_with_hip_joints():
    # Hips -> LHipJoint -> LeftUpLeg -> LeftLeg -> LeftFoot -> LeftToeBase, as in the CMU BVHs;
    # the spine comes after the legs and the arms hang in a T-pose.
    sk = _skeleton(
        ["Hips", "LHipJoint", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
         "RHipJoint", "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase",
         "Spine", "Head", "LeftArm", "LeftHand"],
        [-1, 0, 1, 2, 3, 4, 0, 6, 7, 8, 9, 0, 11, 11, 13],
        [[0, 0, 0], [0, 0, 0], [8, -9, 3], [0, -42, 0], [0, -41, 0], [0, -3, 12],
         [0, 0, 0], [-8, -9, 3], [0, -42, 0], [0, -41, 0], [0, -3, 12],
         [0, 20, 0], [0, 45, 0], [15, 35, 0], [50, 0, 0]],
        end_sites={5: np.array([0, 0, 4.0]), 10: np.array([0, 0, 4.0]), 12: np.array([0, 10, 0.0]),
                   14: np.array([8, 0, 0.0])})
    assert legs(sk) == [Leg(2, 3, 4, 5, "left"), Leg(7, 8, 9, 10, "right")]


def test_legs_daz_style_without_toes_and_buttocks():
    # DAZ: legs after the whole upper body, a short buttock and thigh-twist bone before the
    # thigh, no toe joint (the foot's End Site is the toe point), names l*/r*.
    sk = _skeleton(
        ["hip", "abdomen", "chest", "head", "rButtock", "rThigh", "rShin", "rFoot",
         "lButtock", "lThigh", "lShin", "lFoot"],
        [-1, 0, 1, 2, 0, 4, 5, 6, 0, 8, 9, 10],
        [[0, 0, 0], [0, 10, 0], [0, 20, 0], [0, 30, 0], [-9, 4, 1], [0, -2, -2], [0, -37, 1],
         [0, -45, -5], [9, 4, 1], [0, -2, -2], [0, -37, 1], [0, -45, -5]],
        end_sites={3: np.array([0, 10, 0.0]), 7: np.array([-1, -4, 12.0]), 11: np.array([1, -4, 12.0])})
    assert legs(sk) == [Leg(9, 10, 11, None, "left"), Leg(5, 6, 7, None, "right")]


def test_legs_sides_from_geometry_when_names_say_nothing():
    # Joints named j0..j8: the character faces +Z, so its left leg is the one at +X.
    sk = _skeleton(
        [f"j{i}" for i in range(9)],
        [-1, 0, 1, 2, 3, 0, 5, 6, 7],
        [[0, 0, 0], [-9, -5, 0], [0, -40, 0], [0, -40, 0], [0, -5, 10],
         [9, -5, 0], [0, -40, 0], [0, -40, 0], [0, -5, 10]])
    assert legs(sk) == [Leg(5, 6, 7, 8, "left"), Leg(1, 2, 3, 4, "right")]


def test_legs_sides_from_name_suffixes_over_geometry():
    # Names with _l/_r suffixes win over the rest pose (here mirrored: the '_l' leg at -X).
    sk = _skeleton(
        ["pelvis", "thigh_l", "calf_l", "foot_l", "thigh_r", "calf_r", "foot_r"],
        [-1, 0, 1, 2, 0, 4, 5],
        [[0, 0, 0], [-9, -5, 0], [0, -40, 0], [0, -40, 0], [9, -5, 0], [0, -40, 0], [0, -40, 0]],
        end_sites={3: np.array([0, -5, 10.0]), 6: np.array([0, -5, 10.0])})
    assert legs(sk) == [Leg(1, 2, 3, None, "left"), Leg(4, 5, 6, None, "right")]


def test_no_legs_found():
    # An arm-like chain hanging sideways and a body whose lowest joints are not at the end of
    # two downward bones: no legs, so finishing leaves such a skeleton alone.
    arm = _skeleton(["root", "a", "b", "c"], [-1, 0, 1, 2], [[0, 0, 0], [10, 0, 0], [30, 0, 0], [25, 0, 0]])
    assert legs(arm) == []
    single = _skeleton(["root"], [-1], [[0, 0, 0]])
    assert legs(single) == []


def test_legs_of_every_real_style(cmu):
    from lsopa_cli.stages.ingest import read_clip
    expected = {
        "02/02_01.amc": [("lfemur", "ltibia", "lfoot", "ltoes"), ("rfemur", "rtibia", "rfoot", "rtoes")],
        "01/01_01.bvh": [("LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase"),
                         ("RightUpLeg", "RightLeg", "RightFoot", "RightToeBase")],
        "131/131_01.bvh": [("LeftHip", "LeftKnee", "LeftAnkle", "LeftToe"),
                           ("RightHip", "RightKnee", "RightAnkle", "RightToe")],
        "10/10_01.bvh": [("lThigh", "lShin", "lFoot", None), ("rThigh", "rShin", "rFoot", None)],
    }
    for name, want in expected.items():
        sk = read_clip(str(cmu / name))[0].skeleton
        found = legs(sk)
        got = [tuple(None if j is None else sk.names[j] for j in (leg.hip, leg.knee, leg.ankle, leg.toe))
               for leg in found]
        assert got == want, name
        assert [leg.side for leg in found] == ["left", "right"], name


# --- ground ---------------------------------------------------------------------------------------

def test_ground_level_is_a_robust_low_percentile():
    heights = np.full((200, 2), 5.0)
    heights[:, 1] = 2.0                    # the lower foot joint sets the ground...
    heights[7, 1] = -30.0                  # ...not a single glitch frame
    pos = np.zeros((200, 3, 3))
    pos[:, 1:, 1] = heights
    pos[:, 0, 1] = -100.0                  # a non-foot joint below: ignored
    assert ground_level(pos, [1, 2], percentile=1.0) == pytest.approx(2.0)
    assert ground_level(pos, [1, 2], percentile=0.0) == pytest.approx(-30.0)
    assert ground_level(pos, []) == 0.0


# --- contacts on constructed motions --------------------------------------------------------------

THRESH = ContactParams(height_on_cm=7.0, height_off_cm=9.0, speed_on_cm_s=17.5, speed_off_cm_s=37.5,
              min_contact_s=0.05, min_gap_s=0.05, speed_smooth_s=0.0)   # 6 frames at 120 fps


def _points(height, x=None):
    """[F, 1, 2, 3]: ankle 5 cm above the toe, both following `height` (above their planted
    heights) and moving along X by `x`."""
    n = len(height)
    p = np.zeros((n, 1, 2, 3))
    p[:, 0, 0, 1] = 5.0 + height
    p[:, 0, 1, 1] = height
    if x is not None:
        p[:, 0, :, 0] = np.asarray(x)[:, None]
    return p


def test_height_hysteresis_blips_and_gaps():
    # Heights only: the vertical speeds here (1-2 cm a frame) are let through, so what is
    # tested is the height rule alone (the vertical one has its own test).
    params = replace(THRESH, speed_off_cm_s=1000.0)
    h = np.zeros(100)
    h[10] = 10.0                                     # one frame up: a 1-frame break, filled
    h[20:40] = np.arange(20, 40) - 19.0              # rises 1 cm a frame: 8 at 27 keeps, 9 at 28 ends
    h[40:60] = 20.0
    h[46:49] = 0.0                                   # 3 frames down: a blip, dropped
    h[60:70] = 20.0 - 2.0 * np.arange(10)            # comes down: 8 at 66 does not start, 6 at 67 does
    contact = detect_point_contacts(_points(h), 0.0, FPS, clearance=np.array([[5.0, 0.0]]), params=params)
    expected = np.zeros(100, dtype=bool)
    expected[0:28] = True
    expected[67:] = True
    for point in range(2):
        np.testing.assert_array_equal(contact[:, 0, point], expected)


def test_a_point_falling_or_rising_fast_is_not_in_contact():
    # A foot stepping down from a block: within the height band all the way, barely moving
    # sideways, but falling 0.5 cm a frame (60 cm/s at 120 fps, over speed_off) until frame 40.
    # Low alone would call it planted from frame 26; it lands (is still) at 40.
    h = np.zeros(100)
    h[:40] = 0.5 * (40 - np.arange(40))
    contact = detect_point_contacts(_points(h), 0.0, FPS, clearance=np.array([[5.0, 0.0]]), params=THRESH)
    expected = np.zeros(100, dtype=bool)
    expected[40:] = True            # the central difference at 40 sees half a step: 30 cm/s
    np.testing.assert_array_equal(contact[:, 0, 1], expected)
    # Rising slowly (0.2 cm a frame, 24 cm/s) within the band stays a contact.
    slow = np.minimum(0.2 * np.arange(100), 8.5)
    assert detect_point_contacts(_points(slow), 0.0, FPS, clearance=np.array([[5.0, 0.0]]),
                                 params=THRESH)[:, 0, 1].all()


def test_speed_hysteresis():
    # Per-frame speed (cm/s); a central difference sees the mean of two neighbouring steps.
    u = np.zeros(100)
    u[20:24] = 10.0      # seen as 5, 10, 10, 10
    u[24:27] = 30.0      # 20, 30, 30: between the thresholds, the contact holds
    u[27:50] = 60.0      # 45: ends on frame 27
    u[50:60] = 30.0      # 45, then 30: between the thresholds, no new contact
    #                      60 onwards still: 15 on frame 60 starts one
    x = np.concatenate([[0.0], np.cumsum(u[:-1] / FPS)])
    contact = detect_point_contacts(_points(np.zeros(100), x), 0.0, FPS,
                                    clearance=np.array([[5.0, 0.0]]), params=THRESH)
    expected = np.zeros(100, dtype=bool)
    expected[0:27] = True
    expected[60:] = True
    np.testing.assert_array_equal(contact[:, 0, 0], expected)
    np.testing.assert_array_equal(contact[:, 0, 1], expected)


def test_stand_lift_stand_with_the_leg_api():
    # One leg as joints: hip 0, knee 1, ankle 2, toe 3. The foot stands (frames 0-39), lifts and
    # moves 30 cm forward (40-60), stands again. Heel-off: the ankle rises 1 cm a frame from
    # frame 30 while the toe stays, and the leg counts as in contact while either point is.
    n = 100
    pos = np.zeros((n, 4, 3))
    lift = np.zeros(n)
    lift[40:60] = 20.0 * np.sin(np.pi * (np.arange(40, 60) - 39) / 21)
    heel = lift.copy()
    heel[30:40] = np.linspace(1.0, 10.0, 10)             # heel rises while the toe stays
    forward = np.clip((np.arange(n) - 40) / 20.0, 0, 1) * 30.0
    pos[:, 2, 1] = 8.0 + heel
    pos[:, 3, 1] = 2.0 + lift
    pos[:, 2:, 2] = forward[:, None]
    pos[:, 3, 2] += 12.0
    leg = Leg(0, 1, 2, 3, "left")
    leg_contact, point = detect_contacts(pos, [leg], 0.0, FPS, clearance=np.array([[8.0, 2.0]]),
                                         return_points=True, params=THRESH)
    # The toe leaves when the foot starts moving (frame 39's central difference sees it rise 3 cm
    # in the next frame: 180 cm/s up; frame 40 sees 90 cm/s forward) and is back once it
    # has stopped (frame 60 still sees the last step; 61 is still); the heel leaves as it starts
    # to rise at 120 cm/s, over speed_off (frame 29's central difference sees half the first
    # 1 cm step: 60 cm/s), well before it is 9 cm up.
    assert _runs(point[:, 0, 1]) == [(0, 39), (61, 100)]
    assert _runs(point[:, 0, 0]) == [(0, 29), (61, 100)]
    assert _runs(leg_contact[:, 0]) == [(0, 39), (61, 100)]


def test_clean_runs_keeps_runs_at_the_ends():
    mask = np.array([1, 1, 0, 0, 0, 0, 0, 0, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 1], dtype=bool)
    # min_run 4: the interior 3-frame run is a blip; the runs touching either end may continue
    # outside the frames seen, so they stay.
    out = clean_runs(mask, 4, 2)
    assert _runs(out) == [(0, 2), (18, 19)]
    filled = clean_runs(np.array([1, 1, 1, 1, 0, 1, 1, 1, 1], dtype=bool), 4, 2)
    assert filled.all()


def test_planted_clearance_capped():
    p = np.zeros((50, 1, 2, 3))
    p[:, 0, 0, 1] = 7.0
    p[:, 0, 1, 1] = 40.0          # a point that never comes down is not 'planted at 40 cm'
    c = planted_clearance(p, 1.0)
    assert c[0, 0] == pytest.approx(6.0)
    assert c[0, 1] == pytest.approx(12.0)


# --- real walks -----------------------------------------------------------------------------------

@pytest.mark.parametrize("take", ["02/02_01.amc", "05/05_01.amc"])
def test_real_walk_contacts_alternate(cmu, take):
    from lsopa_cli.stages.ingest import read_clip
    motion = read_clip(str(cmu / take))[0]
    leg_list = legs(motion.skeleton)
    pts = motion_foot_points_cm(motion.skeleton, motion.rotations, motion.root_positions, leg_list)
    ground = ground_level(pts.reshape(len(pts), -1, 3), None)
    positions_cm = global_transforms(motion.skeleton, motion.rotations, motion.root_positions)[1] \
        * motion.skeleton.unit_cm
    contact = detect_contacts(positions_cm, leg_list, ground, motion.fps)     # default thresholds
    n = len(contact)
    # A walk has a foot on the ground all the time.
    assert contact.any(axis=1).mean() > 0.97
    # Steps alternate: ordered by their start, plants go left, right, left, ...
    starts = sorted((s, leg) for leg in range(2) for s, _ in _runs(contact[:, leg]))
    sides = [leg for _, leg in starts]
    assert len(sides) >= 5
    assert all(a != b for a, b in zip(sides[:-1], sides[1:]))
    # Each whole plant (not cut by the take's ends) lasts like a walking stance: 0.4-0.9 s at
    # the 1 m/s of these takes (measured 0.55-0.67 s by eye).
    whole = [(e - s) / motion.fps for leg in range(2) for s, e in _runs(contact[:, leg]) if s > 0 and e < n]
    assert len(whole) >= 4
    assert all(0.4 <= d <= 0.9 for d in whole), whole
