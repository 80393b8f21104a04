"""The feet of the finishing, step by step (contacts -> plan -> targets -> IK), on constructed
motions whose answer is known, and once on a real walk."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lsopa_cli.finishing.contacts import span_contacts
from lsopa_cli.finishing.feet import place_feet
from lsopa_cli.finishing.params import DEFAULT, FinishingParams
from lsopa_cli.finishing.plan import Phase, _give_steps_time, fade_frames, plan_feet
from lsopa_cli.finishing.targets import bump, foot_orientations, quintic
from lsopa_cli.skeleton import Skeleton

from synthetic import FPS, glide_scene, points, pose, root_height, skeleton

BOUND = DEFAULT.blend_speed_cm_s / FPS      # cm a fade may add to a foot's motion per frame


# --- contacts -------------------------------------------------------------------------------------

def test_both_feet_planted_at_both_seams_and_held_by_the_ball_of_the_foot():
    sk, rot, root, t0, t1 = glide_scene()
    c = span_contacts(sk, rot, root, FPS, t0, t1)
    pts = points(sk, rot, root)
    for li in range(2):
        assert c.a_plant[li] is not None and c.b_plant[li] is not None
        assert c.a_plant[li].point == 1 and c.b_plant[li].point == 1    # the toe point: 1 cm up, flat
        np.testing.assert_allclose(c.a_plant[li].position, pts[t0 - 1, li, 1])
        np.testing.assert_allclose(c.b_plant[li].position, pts[t1, li, 1])
    assert c.ground.level_cm == pytest.approx(1.0, abs=1e-6)             # the toes stand at 1 cm


def test_a_foot_rocked_back_on_its_heel_is_held_by_the_heel():
    # The toes of B's first frames point 25 degrees up (heel on the ground): of the points in
    # contact, the heel is nearest its own planted height.
    sk, rot, root, t0, t1 = glide_scene()
    toe_up = Rotation.from_rotvec([-np.radians(25), 0, 0]).as_matrix()
    rot[t1 - 5:, 3] = rot[t1 - 5:, 3] @ toe_up
    c = span_contacts(sk, rot, root, FPS, t0, t1)
    assert c.b_plant[0].point == 0 and c.b_plant[1].point == 1


def test_no_legs_or_no_transition_gives_no_contacts():
    sk = Skeleton(["root", "a", "b"], np.array([-1, 0, 1]), np.array([[0, 0, 0], [10, 0, 0], [10, 0, 0]], float),
                  [("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"),
                   ("Zrotation", "Xrotation", "Yrotation"), ("Zrotation", "Xrotation", "Yrotation")])
    rot = Rotation.from_rotvec(np.random.default_rng(0).normal(size=(10, 3, 3))).as_matrix()
    assert span_contacts(sk, rot, np.zeros((10, 3)), FPS, 3, 7) is None
    assert np.array_equal(place_feet(sk, rot, np.zeros((10, 3)), FPS, 3, 7), rot)
    sk2, rot2, root2, _, _ = glide_scene()
    assert span_contacts(sk2, rot2, root2, FPS, 30, 30) is None


# --- plan -----------------------------------------------------------------------------------------

def _plan(scene):
    sk, rot, root, t0, t1 = scene
    c = span_contacts(sk, rot, root, FPS, t0, t1)
    return c, plan_feet(c, root, t0, t1, FPS)


def _kinds(phases):
    return [ph.kind for ph in phases]


def test_feet_that_must_travel_take_turns_stepping_each_for_a_steps_time():
    c, plans = _plan(glide_scene(distance=20.0, n=200, t0=30, t1=150))
    swings = []
    for phases in plans:
        assert _kinds(phases) == ["plant", "swing", "plant"]
        assert phases[0].start == 30 and phases[-1].end == 150        # covers the transition
        assert all(a.end == b.start for a, b in zip(phases, phases[1:]))
        s = phases[1]
        assert s.end - s.start >= round(DEFAULT.swing_min_s * FPS) - 1
        assert s.length_cm == pytest.approx(20.0, abs=0.5)
        swings.append((s.start, s.end))
    (a0, a1), (b0, b1) = sorted(swings)
    assert a1 <= b0                                  # one foot swings while the other stands
    # Timed by the body: the root glides 20 cm over frames 30-150 and passes the middle of both
    # steps (10 cm on) at frame 90, where the first swing is centred; the second follows it.
    assert abs((a0 + a1) / 2 - 90) <= 2 and b0 - a1 <= 1


def test_a_long_way_takes_several_steps_of_at_most_max_step_legs():
    c, plans = _plan(glide_scene(distance=200.0, n=500, t0=30, t1=430))   # room for 10 swings
    for li, phases in enumerate(plans):
        swings = [ph for ph in phases if ph.kind == "swing"]
        assert len(swings) == int(np.ceil(200.0 / (DEFAULT.max_step_legs * c.leg_cm[li])))
        assert all(s.length_cm <= DEFAULT.max_step_legs * c.leg_cm[li] + 1e-6 for s in swings)
        assert all(a.kind != b.kind for a, b in zip(phases, phases[1:]))     # plant, swing, plant...
    # Steps alternate between the legs.
    order = sorted((ph.start, li) for li, phases in enumerate(plans) for ph in phases if ph.kind == "swing")
    legs_in_turn = [li for _, li in order]
    assert all(a != b for a, b in zip(legs_in_turn, legs_in_turn[1:]))


def test_a_way_two_steps_long_for_each_foot_in_a_second_is_walked_half_step_step_half_step():
    # 60 cm for each foot (over max_step_legs, so two steps each) in 1 s: four swings of a
    # step's time do not fit, two single 60 cm steps would be the longest the feet can take.
    # As a person starts and stops a walk: one foot takes two half steps, the other one full
    # step between them, and they alternate.
    c, plans = _plan(glide_scene(distance=60.0, n=200, t0=30, t1=150))
    swings = {li: [ph for ph in phases if ph.kind == "swing"] for li, phases in enumerate(plans)}
    two, one = sorted(swings, key=lambda li: -len(swings[li]))
    assert (len(swings[two]), len(swings[one])) == (2, 1)
    assert [s.length_cm for s in swings[two]] == pytest.approx([30.0, 30.0], abs=0.5)
    assert swings[one][0].length_cm == pytest.approx(60.0, abs=0.5)
    assert swings[two][0].end <= swings[one][0].start and swings[one][0].end <= swings[two][1].start


def test_feet_needing_different_step_counts_alternate_the_longer_way_first_and_last():
    # The right foot's spot in B lies 25 cm short of the left's: 35 cm, one step; the left
    # foot's 60 cm takes two. Left, right, left, with time enough for each.
    sk, rot, root, t0, t1 = glide_scene(distance=60.0, n=260, t0=30, t1=210)
    c = span_contacts(sk, rot, root, FPS, t0, t1)
    c.points_cm[t1:, 1, :, 2] -= 25.0
    c.b_plant[1].position[2] -= 25.0
    plans = plan_feet(c, root, t0, t1, FPS)
    order = sorted((ph.start, li) for li, phases in enumerate(plans) for ph in phases if ph.kind == "swing")
    assert [li for _, li in order] == [0, 1, 0]
    for phases in plans:
        for ph in phases:
            if ph.kind == "swing":
                assert ph.end - ph.start >= DEFAULT.swing_frames(ph.length_cm, FPS) - 1


def test_a_steps_spots_on_the_way_are_stood_on_flat_at_the_ankles_planted_height():
    # A's last ankles 4 cm up (heels raised), B's 120 cm on; the method's feet pitched 20
    # degrees over the transition. The spots on the way are stood on: the ankle at its planted
    # height (not between A's and B's), the foot flat (the toe point as far under the ankle as
    # when the clips' feet stand on both points), not at the method's pitch.
    sk, rot, root, t0, t1 = glide_scene(distance=120.0, n=400, t0=30, t1=330)
    c = span_contacts(sk, rot, root, FPS, t0, t1)
    c.points_cm[t0 - 1, :, 0, 1] += 4.0
    c.foot_rot[t0:t1] = c.foot_rot[t0:t1] @ Rotation.from_rotvec([np.radians(20), 0, 0]).as_matrix()
    plans = plan_feet(c, root, t0, t1, FPS)
    feet = foot_orientations(c, plans, t0, t1, FPS)
    on_the_way = [(li, ph) for li, phases in enumerate(plans) for ph in phases[1:-1] if ph.kind == "plant"]
    assert on_the_way
    for li, ph in on_the_way:
        assert ph.info.get("stand") and ph.point == 0
        np.testing.assert_allclose(ph.positions[:, 1], c.planted_cm[li, 0])
        drop = np.einsum("nij,j->ni", feet[ph.start:ph.end, li], c.toe_cm[li])[:, 1]
        np.testing.assert_allclose(drop, c.stand_drop_cm[li], atol=1e-6)


def test_a_foot_stepping_alone_takes_one_long_step_rather_than_two_with_no_time_to_stand():
    # Only the left foot moves: 70 cm in 0.6 s. Two steps would need a stand between them
    # (swing_min_s) and not fit; one long step fits at its own pace.
    sk, rot, root, t0, t1 = glide_scene(distance=70.0, n=200, t0=30, t1=102)
    c = span_contacts(sk, rot, root, FPS, t0, t1)
    c.points_cm[t1:, 1] = c.points_cm[t0 - 1, 1]
    c.b_plant[1].position[:] = c.a_plant[1].position
    plans = plan_feet(c, root, t0, t1, FPS)
    assert [ph.kind for ph in plans[1]] == ["plant"]
    swings = [ph for ph in plans[0] if ph.kind == "swing"]
    assert len(swings) == 1 and swings[0].length_cm == pytest.approx(70.0, abs=0.5)
    assert swings[0].end - swings[0].start >= DEFAULT.swing_frames(70.0, FPS) - 1


def test_the_clips_pace_is_the_median_speed_of_their_whole_steps():
    # One window: the left ankle stands, swings 50 cm over frames 10-29 (lift-off after frame 9,
    # landing on 30: 21 frame steps at 120 fps), stands; the right one lifts in place (no step)
    # and is in the air at the window's end (no whole step). Another window: a 30 cm step over
    # 41 frame steps. Median of 285.7 and 87.8 cm/s.
    from lsopa_cli.finishing.contacts import clips_pace
    n = 60
    ankles = np.zeros((n, 2, 3))
    ankles[30:, 0, 2] = 50.0
    contact = np.ones((n, 2, 2), dtype=bool)
    contact[10:30, 0] = False
    contact[20:25, 1] = False
    contact[50:, 1] = False
    ankles2 = np.zeros((n, 2, 3))
    ankles2[45:, 1, 0] = 30.0
    contact2 = np.ones((n, 2, 2), dtype=bool)
    contact2[5:45, 1] = False
    pace = clips_pace([(ankles, contact), (ankles2, contact2)], FPS)
    assert pace == pytest.approx(np.median([50.0 * FPS / 21, 30.0 * FPS / 41]))
    assert clips_pace([(ankles2[:30], contact2[:30])], FPS) == 0.0          # no whole step


def test_steps_go_at_the_clips_pace_when_the_clips_step_faster():
    # The same glide (swings of at least 0.1 s), once at the default pace and once with the
    # clips stepping at 400 cm/s: a 40 cm step swings 40 / 400 s, not 40 / 150 s.
    params = FinishingParams(swing_min_s=0.1)
    sk, rot, root, t0, t1 = glide_scene(distance=40.0, n=200, t0=30, t1=150)
    c = span_contacts(sk, rot, root, FPS, t0, t1, params)
    assert c.step_speed_cm_s == params.step_speed_cm_s        # the glide's clips take no step
    swings = lambda: [ph.end - ph.start for phases in plan_feet(c, root, t0, t1, FPS, params)  # noqa: E731
                      for ph in phases if ph.kind == "swing"]
    assert swings() == [round(40.0 / 150.0 * FPS)] * 2
    c.step_speed_cm_s = 400.0
    assert swings() == [round(40.0 / 400.0 * FPS)] * 2


def test_close_spots_are_one_sliding_plant_not_a_step():
    c, plans = _plan(glide_scene(distance=3.0))
    for phases in plans:
        assert _kinds(phases) == ["plant"]
        pos = phases[0].positions
        np.testing.assert_allclose(pos[0], c.a_plant[0].position if phases is plans[0] else c.a_plant[1].position,
                                   atol=0.01)
        assert np.all(np.diff(pos[:, 2]) >= -1e-9)        # slides forward, never back


def test_a_foot_let_go_has_room_to_fade_before_b():
    # B's first frames have the left foot lifted high (a kick): planted at A only. The plant
    # must end early enough for its correction to fade over the remaining frames.
    sk, rot, root, t0, t1 = glide_scene(distance=20.0)
    n = len(rot)
    lift = np.zeros(n)
    lift[t1 - 10:] = 40.0
    rot = pose(n, lift)
    c, plans = _plan((sk, rot, root, t0, t1))
    assert c.b_plant[0] is None and c.a_plant[0] is not None
    phases = plans[0]
    assert phases[0].kind == "plant" and phases[-1].kind == "free"
    offset = np.linalg.norm(c.a_plant[0].position - c.points_cm[phases[0].end - 1, 0, 1])
    assert t1 - phases[0].end >= fade_frames(offset, FPS)


def plant(start: int, end: int):
    """A plan's plant phase held on the origin by the toe point, for _give_steps_time's tests."""
    return Phase("plant", start, end, 1, np.zeros((end - start, 3)))


def test_a_squeezed_step_starts_earlier_while_the_other_foot_stands():
    # The left foot stands until frame 50, then reaches a plant 35 cm off at 53: three frames
    # for a step that takes swing_frames(35). It starts earlier, out of its own plant, over
    # frames where the right foot stands; where the right foot swings, it does not.
    need = DEFAULT.swing_frames(35.0, FPS)
    left = [plant(0, 50), Phase("swing", 50, 53, length_cm=35.0), plant(53, 100)]
    _give_steps_time([left, [plant(0, 100)]], FPS, DEFAULT)
    assert left[1].start == 53 - need and left[0].end == left[1].start
    assert len(left[0].positions) == left[0].end - left[0].start
    left = [plant(0, 50), Phase("swing", 50, 53, length_cm=35.0), plant(53, 100)]
    right = [plant(0, 40), Phase("swing", 40, 48, length_cm=10.0), plant(48, 100)]
    _give_steps_time([left, right], FPS, DEFAULT)
    assert left[1].start == 48                                  # not while the right foot swings


def test_a_squeezed_step_with_no_standing_frames_before_it_lands_later():
    # The right foot swings until the left one's step begins at 50: no frame to start earlier.
    # It lands later on its plant, after a step's time, but not while the right foot swings again.
    need = DEFAULT.swing_frames(35.0, FPS)
    right = [plant(0, 40), Phase("swing", 40, 50, length_cm=10.0), plant(50, 200)]
    left = [plant(0, 50), Phase("swing", 50, 53, length_cm=35.0), plant(53, 150), Phase("free", 150, 200)]
    _give_steps_time([left, right], FPS, DEFAULT)
    assert (left[1].start, left[1].end) == (50, 50 + need) and left[2].start == left[1].end
    assert len(left[2].positions) == left[2].end - left[2].start
    right = [plant(0, 40), Phase("swing", 40, 50, length_cm=10.0), plant(50, 60),
             Phase("swing", 60, 90, length_cm=10.0), plant(90, 200)]
    left = [plant(0, 50), Phase("swing", 50, 53, length_cm=35.0), plant(53, 200)]
    _give_steps_time([left, right], FPS, DEFAULT)
    assert (left[1].start, left[1].end) == (50, 60)            # not while the right foot swings


def test_a_squeezed_step_with_the_other_foot_free_before_it_starts_earlier_anyway():
    # The right foot moves as the method has it (free) until 50, stands 50-56, then swings: the
    # left foot's 35 cm step, squeezed into the right's stand, has no frame where the right one
    # stands before it and none after it where the right one is not swinging. It starts earlier
    # over the right foot's free frames (never over its swing) instead of being flung.
    need = DEFAULT.swing_frames(35.0, FPS)
    left = [plant(0, 50), Phase("swing", 50, 56, length_cm=35.0), plant(56, 200)]
    right = [Phase("free", 0, 50), plant(50, 56), Phase("swing", 56, 90, length_cm=30.0), plant(90, 200)]
    _give_steps_time([left, right], FPS, DEFAULT)
    assert (left[1].start, left[1].end) == (56 - need, 56) and left[0].end == left[1].start
    assert len(left[0].positions) == left[0].end - left[0].start
    right = [plant(0, 20), Phase("swing", 20, 50, length_cm=30.0), plant(50, 56),
             Phase("swing", 56, 90, length_cm=30.0), plant(90, 200)]
    left = [plant(0, 50), Phase("swing", 50, 56, length_cm=35.0), plant(56, 200)]
    _give_steps_time([left, right], FPS, DEFAULT)
    assert (left[1].start, left[1].end) == (50, 56)            # the right foot swings either side


def test_a_foot_does_not_land_where_the_other_stands():
    # A: both feet planted, 20 cm apart. B: the left foot planted 18 cm across, 2 cm from where
    # the right stands in A, and the right lifted further out (planted at A only). The right must let go by
    # the time the left starts the move that lands it, instead of standing until it lands.
    sk, rot, root, t0, t1 = glide_scene(distance=0.0)
    n = len(rot)
    lift = np.zeros(n)
    lift[t1 - 10:] = 40.0
    rot = pose(n, np.zeros(n), lift)
    c = span_contacts(sk, rot, root, FPS, t0, t1)
    assert c.a_plant[1] is not None and c.b_plant[1] is None
    c.points_cm[t1:, 0, :, 0] -= 18.0                       # B's left foot, across
    c.points_cm[t1:, 1, :, 0] -= 25.0                       # ... and B's right further out (B's stance 27 cm)
    c.b_plant[0].position[0] -= 18.0
    plans = plan_feet(c, root, t0, t1, FPS)
    left, right = plans
    landing = next(k for k, ph in enumerate(left) if ph.kind == "plant" and ph.start > t0
                   and abs(ph.positions[0][0] - c.b_plant[0].position[0]) < 1e-6)
    assert right[0].kind == "plant" and right[1].kind == "free"
    assert right[0].end <= left[landing - 1].start            # gone before the left comes down
    assert np.linalg.norm((c.points_cm[t0 - 1, 1, 0] - c.points_cm[t1, 0, 0])[[0, 2]]) < 5.0


# --- targets and the legs -------------------------------------------------------------------------

def test_a_foot_turning_at_the_seam_comes_to_rest_smoothly():
    # A's left foot pitches 0.5 degrees a frame over its last frames (a heel rising at
    # push-off) and is planted at A's seam only (B has it up in a kick): over the plant the foot
    # keeps turning at that rate at first, slowing down, instead of stopping dead at the seam.
    sk, rot, root, t0, t1 = glide_scene(distance=0.0)
    lift = np.zeros(len(rot))
    lift[t1 - 10:] = 40.0
    rot = pose(len(rot), lift)
    c = span_contacts(sk, rot, root, FPS, t0, t1)
    rate = np.radians(0.5)
    for k in range(t0):
        c.foot_rot[k, 0] = Rotation.from_rotvec([rate * (k - t0 + 1), 0, 0]).as_matrix() @ c.foot_rot[k, 0]
    plans = plan_feet(c, root, t0, t1, FPS)
    assert plans[0][0].kind == "plant" and plans[0][0].start == t0
    feet = foot_orientations(c, plans, t0, t1, FPS)
    turn = Rotation.from_matrix(feet[1:, 0]) * Rotation.from_matrix(feet[:-1, 0]).inv()
    step = np.linalg.norm(turn.as_rotvec(), axis=1)              # step[k]: frame k -> k + 1
    assert step[t0 - 1] == pytest.approx(rate, rel=0.15)          # the seam: no stop
    end = plans[0][0].end
    tau = DEFAULT.blend_min_s * FPS
    assert end - t0 >= tau
    assert np.all(np.diff(step[t0 - 1:end - 1]) <= 1e-12)         # slowing down, never faster
    assert step[end - 2] < 0.5 * rate                             # ... to near rest within the plant


def test_a_foot_planted_from_seam_to_seam_turns_on_from_a_and_into_b_without_a_jump():
    # Both seams turning (A's foot at 0.5 degrees a frame, B's at 0.3 about another axis): the
    # foot held over the whole transition leaves A at A's rate, meets B at B's, and never turns
    # faster than the faster of the two in between.
    sk, rot, root, t0, t1 = glide_scene(distance=0.0)
    c = span_contacts(sk, rot, root, FPS, t0, t1)
    ra, rb = np.radians(0.5), np.radians(0.3)
    n = len(c.foot_rot)
    for k in range(n):
        if k < t0:
            c.foot_rot[k, 0] = Rotation.from_rotvec([ra * (k - t0 + 1), 0, 0]).as_matrix() @ c.foot_rot[k, 0]
        if k >= t1:
            c.foot_rot[k, 0] = Rotation.from_rotvec([0, 0, rb * (k - t1)]).as_matrix() @ c.foot_rot[k, 0]
    plans = plan_feet(c, root, t0, t1, FPS)
    assert [(ph.kind, ph.start, ph.end) for ph in plans[0]] == [("plant", t0, t1)]
    feet = foot_orientations(c, plans, t0, t1, FPS)
    step = np.linalg.norm((Rotation.from_matrix(feet[1:, 0]) * Rotation.from_matrix(feet[:-1, 0]).inv())
                          .as_rotvec(), axis=1)
    assert step[t0 - 1] == pytest.approx(ra, rel=0.15)
    assert step[t1 - 1] == pytest.approx(rb, rel=0.15)
    assert step[t0 - 1:t1].max() <= 1.2 * ra


def test_a_foot_sliding_between_two_plants_turns_from_one_to_the_other():
    # Three plants of the toe: A's, a slide, B's; the decoded foot yaws 0 -> 20 degrees over the
    # transition. Each held plant keeps its own orientation; the slide turns the foot from the
    # first's to the last's, so no frame turns the foot by more than a slow slide's step (each
    # plant anchored on its own frame would turn it 10 degrees in one frame at both ends).
    from lsopa_cli.finishing.plan import Phase
    sk, rot, root, t0, t1 = glide_scene(distance=0.0)
    c = span_contacts(sk, rot, root, FPS, t0, t1)
    yaw = np.radians(20.0) * np.clip((np.arange(len(rot)) - t0 + 1) / (t1 - t0 + 1), 0, 1)
    for k in range(len(rot)):
        c.foot_rot[k, 0] = Rotation.from_rotvec([0, yaw[k], 0]).as_matrix() @ c.foot_rot[k, 0]
    spot = c.points_cm[t0 - 1, 0, 1]
    held = lambda s, e, **kw: Phase("plant", s, e, 1, np.repeat(spot[None], e - s, 0), **kw)  # noqa: E731
    plans = [[held(t0, 40), held(40, 60, info={"slide": True}), held(60, t1)],
             [held(t0, t1)]]
    feet = foot_orientations(c, plans, t0, t1, FPS)
    step = np.degrees(np.linalg.norm((Rotation.from_matrix(feet[1:, 0]) * Rotation.from_matrix(feet[:-1, 0]).inv())
                                     .as_rotvec(), axis=1))
    assert step[t0 - 1:t1].max() < 2.0


def test_flat_rotations_pitch_the_foot_to_the_standing_drop_and_keep_its_heading():
    # A foot yawed 30 degrees and pitched 25 degrees toe-up: flattened, its toe point lies the
    # asked 2 cm under the ankle, points the same way across the floor, and is still a rotation.
    from lsopa_cli.finishing.targets import flat_rotations
    toe = np.array([0.0, -6.0, 17.0])
    r = (Rotation.from_rotvec([0, np.radians(30), 0]) * Rotation.from_rotvec([-np.radians(25), 0, 0])).as_matrix()
    flat = flat_rotations(r[None], toe, -2.0)[0]
    before, after = r @ toe, flat @ toe
    assert after[1] == pytest.approx(-2.0, abs=1e-9)
    assert np.arctan2(after[0], after[2]) == pytest.approx(np.arctan2(before[0], before[2]), abs=1e-9)
    np.testing.assert_allclose(flat @ flat.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(flat) == pytest.approx(1.0)


def _long_heel_plant(point, pitch_deg):
    """A 1.2 s plant of one foot from seam to seam, its foot pitched `pitch_deg` (toe up) all
    the while, held by `point`; the contacts say the foot stands with its toe 2 cm under the
    ankle."""
    from lsopa_cli.finishing.plan import Phase
    sk, rot, root, t0, t1 = glide_scene(distance=0.0, n=260, t0=40, t1=184)
    c = span_contacts(sk, rot, root, FPS, t0, t1)
    tilt = Rotation.from_rotvec([-np.radians(pitch_deg), 0, 0]).as_matrix()
    c.foot_rot[:, 0] = c.foot_rot[:, 0] @ tilt
    c.stand_drop_cm[:] = -2.0
    spot = c.points_cm[t0 - 1, 0, point]
    held = lambda s, e: Phase("plant", s, e, point, np.repeat(spot[None], e - s, 0))  # noqa: E731
    plans = [[held(t0, t1)], [held(t0, t1)]]
    return c, foot_orientations(c, plans, t0, t1, FPS), t0, t1


def test_a_foot_held_on_its_heel_for_long_comes_down_flat_and_back_to_b_smoothly():
    # Caught by the seam on its heel, toe 25 degrees up, for 1.2 s: the toe comes down to the
    # standing drop within settle_s, stays there, and turns back to B's pitch by B's seam,
    # never turning faster than a foot setting down does.
    c, feet, t0, t1 = _long_heel_plant(point=0, pitch_deg=25.0)
    n = int(round(DEFAULT.settle_s * FPS))
    drop = np.einsum("nij,j->ni", feet[:, 0], c.toe_cm[0])[:, 1]
    np.testing.assert_allclose(drop[t0 + n + 1:t1 - n - 1], -2.0, atol=1e-6)
    before = np.einsum("nij,j->ni", c.foot_rot[:, 0], c.toe_cm[0])[:, 1]
    assert drop[t0] == pytest.approx(before[t0], abs=0.3)              # starts where A left it
    np.testing.assert_allclose(feet[t1 - 1, 0], c.foot_rot[t1, 0], atol=0.01)   # ends at B's
    step = np.degrees(np.linalg.norm((Rotation.from_matrix(feet[1:, 0]) * Rotation.from_matrix(feet[:-1, 0]).inv())
                                     .as_rotvec(), axis=1))
    assert step[t0 - 1:t1].max() < 2 * 25.0 / n


def test_a_foot_held_by_the_ankle_with_its_heel_up_is_not_flattened_into_the_air():
    # Toe 20 degrees down, held by the ankle: flattening about the ankle would lift the toe off
    # the floor, so the foot keeps its pitch.
    c, feet, t0, t1 = _long_heel_plant(point=0, pitch_deg=-20.0)
    np.testing.assert_allclose(feet[t0 + 40:t1 - 40, 0], c.foot_rot[t0 + 40:t1 - 40, 0], atol=1e-9)


def test_swing_curves_start_and_end_still():
    u = np.linspace(0, 1, 1001)
    for f, end in ((quintic, 1.0), (bump, 0.0)):
        y = f(u)
        assert y[0] == 0 and y[-1] == pytest.approx(end)
        d = np.gradient(y, u)
        assert abs(d[0]) < 0.05 and abs(d[-1]) < 0.05       # one-sided difference of a 0-slope start
        dd = np.gradient(d, u)
        assert abs(dd[1]) < 0.5 and abs(dd[-2]) < 0.5       # and of a 0-acceleration start
    assert bump(0.5) == pytest.approx(1.0) and quintic(0.5) == pytest.approx(0.5)


def test_glide_becomes_steps_planted_feet_stay_and_nothing_pops():
    sk, rot, root, t0, t1 = glide_scene(distance=20.0, n=200, t0=30, t1=150)
    rot_in = rot.copy()
    out, (c, plans, targets) = place_feet(sk, rot, root, FPS, t0, t1, return_plan=True)
    assert np.array_equal(rot, rot_in)
    assert np.array_equal(out[:t0], rot[:t0]) and np.array_equal(out[t1:], rot[t1:])
    before, after = points(sk, rot, root), points(sk, out, root)
    for li, phases in enumerate(plans):
        for ph in phases:
            if ph.kind == "plant":
                held = after[ph.start:ph.end, li, ph.point]
                np.testing.assert_allclose(held, ph.positions, atol=0.05)   # the IK reaches: no slide
            if ph.kind == "swing":
                lift = after[ph.start:ph.end, li, 0, 1] - before[t0 - 1, li, 0, 1]
                assert lift.max() >= DEFAULT.lift(ph.length_cm) * 0.9       # it lifts, not glides
    # The decoded feet skate 20 cm; finished, they move only in their swings and never jerk.
    accel = np.linalg.norm(np.diff(after[t0 - 1:t1 + 1], n=2, axis=0), axis=-1)
    assert accel.max() < 0.2                                               # cm/frame^2
    assert after[..., 1].min() >= -1e-6


def test_a_stepping_foot_rises_off_its_spot_before_it_is_carried_and_lands_the_same_way():
    # While a swinging ankle is within 3 cm of its height on the plant (where the skating
    # measure still counts it as in contact) it travels under a tenth of its step, leaving and
    # landing; lifted and carried at once (lift_lead 0) it would travel over a tenth.
    sk, rot, root, t0, t1 = glide_scene(distance=20.0, n=200, t0=30, t1=150)

    def low_travel(params):
        _, (c, plans, targets) = place_feet(sk, rot, root, FPS, t0, t1, params, return_plan=True)
        shares = []
        for li, phases in enumerate(plans):
            for ph in phases:
                if ph.kind != "swing":
                    continue
                path = targets[ph.start - 1:ph.end + 1, li]
                low = path[:, 1] < min(path[0, 1], path[-1, 1]) + 3.0
                way = np.linalg.norm((path[-1] - path[0])[[0, 2]])
                near = np.minimum(np.linalg.norm((path - path[0])[:, [0, 2]], axis=1),
                                  np.linalg.norm((path - path[-1])[:, [0, 2]], axis=1))
                shares.append(near[low].max() / way)
        assert shares
        return max(shares)
    assert low_travel(DEFAULT) < 0.1
    assert low_travel(FinishingParams(lift_lead=0.0)) > 0.1


def test_letting_go_adds_at_most_the_fade_bound_to_the_foot():
    # The decoded foot lifts 30 frames before B: room for the fades.
    sk, rot, root, t0, t1 = glide_scene(distance=20.0)
    n = len(rot)
    lift = np.zeros(n)
    lift[t1 - 30:] = 40.0
    rot = pose(n, lift)
    out, (c, plans, _) = place_feet(sk, rot, root, FPS, t0, t1, return_plan=True)
    before, after = points(sk, rot, root), points(sk, out, root)
    free = plans[0][-1]
    k = slice(free.start - 1, free.end + 1)
    moved = np.linalg.norm(np.diff(after[k, 0, 0], axis=0), axis=-1)
    decoded = np.linalg.norm(np.diff(before[k, 0, 0], axis=0), axis=-1)
    assert (moved <= decoded + BOUND + 1e-6).all()


def test_a_foot_let_go_too_late_for_the_fades_steps_off_rising_first_and_arrives_moving_as_b():
    # The decoded foot lifts only 10 frames before B (too few for the fades): the foot leaves
    # its plant from rest, rises before it travels, and meets B's foot moving as B's does
    # (B's hip keeps flexing, 2 degrees a frame).
    sk, rot, root, t0, t1 = glide_scene(distance=20.0)
    n = len(rot)
    k = np.arange(n)
    lift = np.where(k >= t1 - 10, 40.0 + 2.0 * np.maximum(k - t1, 0), 0.0)
    rot = pose(n, lift)
    out, (c, plans, _) = place_feet(sk, rot, root, FPS, t0, t1, return_plan=True)
    free = plans[0][-1]
    assert free.kind == "free" and free.end == t1
    step = np.diff(points(sk, out, root)[:, 0, 0], axis=0)        # step[j]: frame j -> j + 1
    s = free.start
    assert np.linalg.norm(step[s - 1]) <= BOUND                              # from rest
    assert (step[s - 1:s + 3, 1] > np.linalg.norm(step[s - 1:s + 3][:, [0, 2]], axis=1)).all()   # up first
    np.testing.assert_allclose(step[t1 - 1], step[t1], atol=BOUND / 2)        # B's own velocity


def test_a_step_between_a_moving_foot_and_a_plant_leaves_and_arrives_at_their_velocities():
    # A foot coming down at 1 cm a frame (A's seam) lands on a plant 60 frames later, 30 cm on:
    # the step leaves at A's velocity, arrives still, and is lifted in the middle like a swing.
    from lsopa_cli.finishing.targets import _step_between
    target = np.zeros((100, 3))
    target[:20, 1] = 10.0 + (20 - np.arange(20)) * 1.0          # frames 0-19 coming down
    s, e = 20, 80
    target[e:, 2] = 30.0                                          # the plant from frame 80
    _step_between(target, s, e, FPS, DEFAULT)
    step = np.diff(target, axis=0)
    np.testing.assert_allclose(step[s - 1], step[s - 2], atol=0.1)           # leaves at A's velocity
    np.testing.assert_allclose(step[e - 1], step[e], atol=0.1)               # lands still
    middle = (target[s - 1, 1] + target[e, 1]) / 2
    # Lifted like a swing: above the straight line by the lift less the way A's downward
    # velocity coasts (at most 1 cm a frame over blend_min_s), half of it by the middle.
    coast = 1.0 * DEFAULT.blend_min_s * FPS
    assert target[(s + e) // 2, 1] > middle + DEFAULT.lift(30.0) - 0.5 * coast - 0.1
    assert (np.diff(target[e - 10:e + 1, 2]) >= 0).all()                      # no overshoot back


def test_a_sinking_body_gets_its_feet_lifted_to_the_floor_and_no_higher():
    # No contacts in the transition (the decoded body sinks up to 6 cm), feet planted at neither
    # seam's spot... here A and B stand, so the feet plant; the floor then holds every frame.
    sk = skeleton()
    n, t0, t1 = 80, 30, 50
    k = np.arange(n)
    rot = pose(n, np.zeros(n))
    root = np.zeros((n, 3))
    root[:, 1] = root_height(sk) - 6.0 * np.sin(np.pi * np.clip((k - t0 + 1) / (t1 - t0 + 1), 0, 1))
    out = place_feet(sk, rot, root, FPS, t0, t1)
    after = points(sk, out, root)
    assert after[t0:t1, ..., 1].min() >= 1.0 - 0.05        # the toes stay on their 1 cm spot
    np.testing.assert_allclose(after[t0:t1, :, 1, 1], 1.0, atol=0.05)


def test_legs_never_pass_through_each_other():
    # The decoded left foot sweeps across to the right foot's place and back (in the air): the
    # finished ankles keep legs_apart of the clips' closest approach.
    sk, rot, root, t0, t1 = glide_scene(distance=0.0)
    n = len(rot)
    lift = np.zeros(n)
    lift[t0:t1] = 30.0 * np.sin(np.pi * (np.arange(t0, t1) - t0 + 1) / (t1 - t0 + 1)) ** 2
    rot = pose(n, lift)
    cross = np.zeros(n)
    cross[t0:t1] = np.radians(25.0) * np.sin(np.pi * (np.arange(t0, t1) - t0 + 1) / (t1 - t0 + 1))
    # Swing the left thigh inward (about the forward axis) so the left ankle crosses under the body.
    rot[:, 1] = Rotation.from_rotvec(np.outer(-cross, [0, 0, 1])).as_matrix() @ rot[:, 1]
    before = points(sk, rot, root)
    apart = lambda p: np.linalg.norm((p[:, 1, 0] - p[:, 0, 0])[:, [0, 2]], axis=1)  # noqa: E731
    clips = apart(before[np.r_[0:t0, t1:n]]).min()
    assert apart(before[t0:t1]).min() < 0.3 * clips                  # the decoded legs cross
    after = points(sk, place_feet(sk, rot, root, FPS, t0, t1), root)
    assert apart(after[t0:t1]).min() >= DEFAULT.legs_apart * clips - 0.05


def test_a_shin_swinging_past_the_other_is_moved_across_its_way_not_along_it():
    # The second shin passes the first front to back, 0.5 cm to its side (+x): their offset
    # runs from 10 cm ahead to 10 cm behind. Pushed along that way the shin would only pass a
    # moment later; it makes way to the side it passes on. Through each other exactly, across
    # the way all the same, on the side of their mean offset.
    from lsopa_cli.finishing.feet import _apart
    z = np.linspace(10.0, -10.0, 21)
    way = np.stack([np.full(21, 0.5), np.zeros(21), z], axis=1)
    np.testing.assert_allclose(_apart(way, 8, 13, 10.0), [1.0, 0.0, 0.0], atol=1e-9)
    way[:, 0] = np.where(np.abs(z) < 1e-9, 0.0, 0.2)
    np.testing.assert_allclose(_apart(way, 8, 13, 10.0), [1.0, 0.0, 0.0], atol=1e-9)


def test_a_leg_swinging_past_the_other_goes_round_it_on_its_own_hips_side():
    # A step into crossed feet: the second foot passes the first front to back (within 10 cm
    # of it from frame 1 to 19) on a path 0.5 cm to its -x side, but its hip is 18 cm to the +x
    # side. Where they come closest says -x; the leg goes round on its hip's side (+x), so knee
    # and foot stay on one side and the shins do not cross like an X.
    from types import SimpleNamespace
    from lsopa_cli.finishing.feet import _apart
    z = np.linspace(10.0, -10.0, 21)
    way = np.stack([np.full(21, -0.5), np.zeros(21), z], axis=1)
    hips = np.zeros((21, 2, 3))
    hips[:, 1, 0] = 18.0
    c = SimpleNamespace(hips_cm=hips)
    np.testing.assert_allclose(_apart(way, 1, 20, 10.0), [-1.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(_apart(way, 1, 20, 10.0, c, (0, 21)), [1.0, 0.0, 0.0], atol=1e-9)
    # A cross-over: the step runs along the hips' line (the foot crosses from one side of the
    # other to the far one, passing 0.5 cm behind it): it passes behind, where it comes closest.
    cross = np.stack([-z, np.zeros(21), np.full(21, -0.5)], axis=1)
    np.testing.assert_allclose(_apart(cross, 1, 20, 10.0, c, (0, 21)), [0.0, 0.0, -1.0], atol=1e-9)
    # A foot moving into the other and back (a step shorter than the gap to keep) keeps off on
    # the side it comes from, whatever the hips.
    bump = np.stack([np.full(21, -0.5), np.zeros(21), 2.0 - np.abs(np.linspace(-2.0, 2.0, 21))], axis=1)
    np.testing.assert_allclose(_apart(bump, 1, 20, 10.0, c, (0, 21)), [-1.0, 0.0, 0.0], atol=1e-9)


def test_parameters_are_validated():
    with pytest.raises(ValueError):
        FinishingParams(swing_min_s=0)
    with pytest.raises(ValueError):
        FinishingParams(settle_s=0)
    with pytest.raises(ValueError):
        FinishingParams(lift_cm=(10.0, 5.0))
    assert DEFAULT.lift(10.0) == DEFAULT.lift_cm[0] and DEFAULT.lift(100.0) == DEFAULT.lift_cm[1]
    assert DEFAULT.swing_frames(600.0, 100.0) == 400      # 6 m at 150 cm/s


# --- a real walk ----------------------------------------------------------------------------------

def test_real_walk_gap_filled_by_slerp(cmu):
    # 02_01 with 63 frames cut and filled by slerp (a crude transition that glides the feet):
    # A's and B's frames stay, every plant holds its point, nothing under the floor.
    from scipy.spatial.transform import Slerp

    from lsopa_cli.stages.ingest import read_clip
    motion = read_clip(str(cmu / "02" / "02_01.amc"))[0]
    sk = motion.skeleton
    s0, t0, t1, s1 = 41, 60, 123, 183
    rot = motion.rotations[s0:s1].copy()
    root = motion.root_positions[s0:s1].copy()
    x = np.arange(1, t1 - t0 + 1) / (t1 - t0 + 1)
    for j in range(sk.n_joints):
        rot[t0:t1, j] = Slerp([0, 1], Rotation.from_matrix(rot[[t0 - 1, t1], j]))(x).as_matrix()
    root[t0:t1] = root[t0 - 1] + x[:, None] * (root[t1] - root[t0 - 1])
    out, (c, plans, _) = place_feet(sk, rot, root, motion.fps, t0, t1, return_plan=True)
    assert np.array_equal(out[:t0], rot[:t0]) and np.array_equal(out[t1:], rot[t1:])
    from lsopa_cli.body import motion_foot_points_cm
    after = motion_foot_points_cm(sk, out, root)
    kinds = {ph.kind for phases in plans for ph in phases}
    assert "plant" in kinds
    for li, phases in enumerate(plans):
        for ph in phases:
            if ph.kind == "plant":
                np.testing.assert_allclose(after[ph.start:ph.end, li, ph.point], ph.positions, atol=0.5)
    assert after[t0:t1, ..., 1].min() >= c.floor_cm.min() - 1e-6


def test_a_way_too_long_for_its_time_takes_fewer_longer_steps_not_quicker_ones():
    # 200 cm in 2.5 s: five 40 cm steps a foot would need 3 s of swings at a step's own pace.
    c, plans = _plan(glide_scene(distance=200.0, n=400, t0=30, t1=330))
    for li, phases in enumerate(plans):
        swings = [ph for ph in phases if ph.kind == "swing"]
        assert 1 < len(swings) < int(np.ceil(200.0 / (DEFAULT.max_step_legs * c.leg_cm[li])))
        for s in swings:       # squeezed at most to fit (320 frames of swings in 300), not more
            assert s.end - s.start >= 0.9 * DEFAULT.swing_frames(s.length_cm, FPS)


def test_a_short_glide_between_held_frames_is_lifted_clear_of_the_floor():
    # A foot gliding 1 cm a frame (120 cm/s) at its planted height for 20 free frames between
    # held ones: shorter than two skim rises (0.15 s = 18 frames each), the lift rises over a
    # third of the stretch and so reaches skim_cm in its middle; held frames stay unlifted.
    from lsopa_cli.finishing.targets import _skim_lift
    n = 60
    target = np.zeros((n, 3))
    target[:, 0] = np.arange(n) * 1.0
    rel = np.zeros((n, 2, 3))                      # both points at the ankle, planted at y = 0
    fixed = np.ones(n, dtype=bool)
    fixed[20:40] = False
    lift = _skim_lift(target, rel, np.zeros(2), fixed, FPS, DEFAULT)
    assert lift[29] == pytest.approx(DEFAULT.skim_cm)
    assert np.all(lift[fixed] == 0.0)
    assert np.abs(np.diff(lift)).max() < DEFAULT.skim_cm / 3     # rises over several frames


def test_a_foot_gliding_just_under_its_planted_height_clears_the_floor_like_any_other():
    # The left foot is free over the transition and glides forward 1 cm a frame half a
    # centimetre under its planted height (within the depth the clips' own contacts reach, 2 cm):
    # it is on the ground, so the skim lift takes its lowest point to skim_cm above the planted
    # height, not just skim_cm above where it was.
    from lsopa_cli.body import Ground
    from lsopa_cli.finishing.plan import Phase
    from lsopa_cli.finishing.targets import ankle_targets
    sk, rot, root, t0, t1 = glide_scene(distance=0.0, n=160, t0=30, t1=130)
    c = span_contacts(sk, rot, root, FPS, t0, t1)
    c.ground = Ground(c.ground.level_cm, c.ground.level_cm - 2.0)
    c.floor_cm = c.floor_cm - 2.0
    k = np.arange(t0, t1)
    c.points_cm[t0:t1, 0, :, 1] -= 0.5
    c.points_cm[t0:t1, 0, :, 2] += (k - t0 + 1)[:, None] * 1.0
    spot = c.points_cm[t0 - 1, 1, 1]
    plans = [[Phase("free", t0, t1)], [Phase("plant", t0, t1, 1, np.repeat(spot[None], t1 - t0, 0))]]
    targets = ankle_targets(c, plans, t0, t1, FPS)
    toe = targets[:, 0] + np.einsum("fij,j->fi", c.foot_rot[:, 0], c.toe_cm[0])
    lowest = np.minimum(targets[:, 0, 1] - c.planted_cm[0, 0], toe[:, 1] - c.planted_cm[0, 1])
    np.testing.assert_allclose(lowest[70:90], DEFAULT.skim_cm, atol=1e-6)


# --- knee pacing ----------------------------------------------------------------------------------

def _straight_leg_scene(a_bend_deg_per_frame=0.0):
    """One leg (thigh = shin = 42 cm) hanging straight under a still hip; on A's frames the knee
    may flex back and forth by the given angle per frame. Targets: the ankle 1 cm up over the
    whole transition (a floor catching a straight leg), the decoded ankle elsewhere."""
    from types import SimpleNamespace
    n, t0, t1, thigh = 40, 10, 30, 42.0
    hip = np.tile([0.0, 84.0, 0.0], (n, 1))
    bend = np.zeros(n)
    bend[:t0:2] = np.radians(a_bend_deg_per_frame)
    reach = np.sqrt(2 * thigh ** 2 * (1 + np.cos(bend)))
    ankle = hip - reach[:, None] * np.array([0.0, 1.0, 0.0])
    pts = np.zeros((n, 1, 2, 3))
    pts[:, 0, 0] = ankle
    c = SimpleNamespace(legs=[None], hips_cm=hip[:, None], points_cm=pts)
    targets = ankle[:, None].copy()
    targets[t0:t1, 0, 1] += 1.0
    return c, targets, np.array([thigh]), np.array([thigh]), t0, t1


def _bends(c, targets, thigh):
    from lsopa_cli.finishing.ik import knee_bend
    return knee_bend(np.linalg.norm(targets[:, 0] - c.hips_cm[:, 0], axis=1), thigh[0], thigh[0])


def test_a_straight_knee_bends_no_faster_than_allowed_and_then_reaches_its_target():
    from lsopa_cli.finishing.targets import pace_knees
    c, targets, thigh, shin, t0, t1 = _straight_leg_scene()
    paced = pace_knees(targets, c, thigh, shin, t0, t1, FPS)
    want, got = _bends(c, targets, thigh), _bends(c, paced, thigh)
    # 1 cm off a straight 84 cm leg is a 17.7 degree bend: at once without pacing.
    assert np.degrees(want[t0]) == pytest.approx(17.7, abs=0.1)
    step = np.degrees(np.abs(np.diff(got)))
    assert step.max() <= DEFAULT.knee_speed_deg_s / FPS + 1e-9
    # ... over 4 frames at 5 degrees a frame, then the target as it was, to the bit.
    np.testing.assert_array_equal(paced[t0 + 4:t1 - 4], targets[t0 + 4:t1 - 4])
    np.testing.assert_array_equal(paced[:t0], targets[:t0])
    np.testing.assert_array_equal(paced[t1:], targets[t1:])
    # A paced target stays on its line to the hip.
    line = targets[t0:t1, 0] - c.hips_cm[t0:t1, 0]
    moved = paced[t0:t1, 0] - c.hips_cm[t0:t1, 0]
    np.testing.assert_allclose(np.cross(line, moved), 0.0, atol=1e-9)


def test_knees_as_fast_as_the_clips_own_are_not_slowed():
    from lsopa_cli.finishing.targets import pace_knees
    c, targets, thigh, shin, t0, t1 = _straight_leg_scene(a_bend_deg_per_frame=20.0)
    paced = pace_knees(targets, c, thigh, shin, t0, t1, FPS)
    np.testing.assert_array_equal(paced, targets)      # A's knee moves 20 degrees a frame: 17.7 is allowed


def test_a_knee_passing_the_other_shin_turns_out_about_its_hip_ankle_line_with_the_foot_in_place():
    """Hips 6 cm apart, straight legs in A and B; in the transition the left leg bends (hip 30,
    knee 60 degrees) while the straight right leg swings forward until its knee is 2 cm beside
    the left knee: the bent knee turns out, the ankles and the bones stay, A's and B's frames
    are untouched, no knee turns past knee_turn_deg."""
    from lsopa_cli.finishing.feet import _knees_apart, shin_gap
    from lsopa_cli.skeleton import global_transforms
    base = skeleton()
    offsets = base.offsets.copy()
    offsets[1, 0], offsets[5, 0] = 3.0, -3.0
    sk = Skeleton(base.names, base.parents, offsets, base.channels, base.end_sites, 1.0)
    n, t0, t1 = 60, 20, 40
    k = np.arange(n)
    w = np.clip(np.minimum(k - (t0 - 1), t1 - k) / 6.0, 0, 1)
    rot = np.broadcast_to(np.eye(3), (n, 11, 3, 3)).copy()
    flex = np.radians(30.0) * w
    rot[:, 1] = Rotation.from_rotvec(np.outer(-flex, [1, 0, 0])).as_matrix()
    rot[:, 2] = Rotation.from_rotvec(np.outer(2 * flex, [1, 0, 0])).as_matrix()
    # The right thigh from its hip toward 2 cm inside the left knee (3, 85 - 42 cos 30, 42 sin 30).
    toward = np.array([4.0, -42 * np.cos(np.radians(30)), 42 * np.sin(np.radians(30))])
    swing = np.cross([0.0, -1.0, 0.0], toward / np.linalg.norm(toward))
    angle = np.arcsin(np.linalg.norm(swing))
    rot[:, 5] = Rotation.from_rotvec(np.outer(w * angle, swing / np.linalg.norm(swing))).as_matrix()
    root = np.tile([0.0, 90.0, 0.0], (n, 1))

    def cm(r):
        return global_transforms(sk, r, root)[1] * sk.unit_cm

    c = span_contacts(sk, rot, root, FPS, t0, t1)
    before = cm(rot)
    gap_before = shin_gap(before, c.legs)[0]
    least = DEFAULT.legs_apart * float(np.r_[gap_before[:t0], gap_before[t1:]].min())
    assert gap_before[t0:t1].min() < 0.7 * least                     # the knee nearly meets the shin
    out = _knees_apart(sk, rot, root, c, least, t0, t1, FPS, DEFAULT)
    after = cm(out)
    gap_after = shin_gap(after, c.legs)[0]
    assert gap_after[t0:t1].min() > gap_before[t0:t1].min() + 0.25 * least   # turned out
    np.testing.assert_array_equal(out[:t0], rot[:t0])
    np.testing.assert_array_equal(out[t1:], rot[t1:])
    for leg in c.legs:
        np.testing.assert_allclose(after[:, leg.ankle], before[:, leg.ankle], atol=1e-9)
        np.testing.assert_allclose(np.linalg.norm(after[:, leg.knee] - after[:, leg.hip], axis=1), 42.0, atol=1e-9)
        axis = after[:, leg.ankle] - after[:, leg.hip]
        axis /= np.linalg.norm(axis, axis=1, keepdims=True)

        def off(p):
            v = p[:, leg.knee] - p[:, leg.hip]
            return v - np.sum(v * axis, axis=1, keepdims=True) * axis
        a, b = off(before), off(after)
        bent = np.linalg.norm(a, axis=1) > 1.0
        cos = np.sum(a * b, axis=1)[bent] / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))[bent]
        assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max(initial=0.0) <= DEFAULT.knee_turn_deg + 1e-6


def test_a_foot_let_go_into_free_motion_leaves_its_spot_upward():
    # The decoded foot is dragged forward with the gliding root and lifts only slowly (1 degree
    # of hip flexion a frame from 30 frames before B): let go of its plant into free motion, its
    # held point must not slide while it is still within 3 cm of its planted height (where the
    # skating measure counts it as in contact); without the rule it slides there. Catching up
    # afterwards adds at most the fade bound to the foot's horizontal motion.
    import lsopa_cli.finishing.targets as targets
    sk, rot, root, t0, t1 = glide_scene(distance=20.0)
    n = len(rot)
    rot = pose(n, np.clip(np.arange(n) - (t1 - 30), 0, None) * 1.0)

    def run():
        out, (c, plans, _) = place_feet(sk, rot, root, FPS, t0, t1, return_plan=True)
        free, held = plans[0][-1], plans[0][-2]
        assert free.kind == "free" and held.kind == "plant"
        k = slice(free.start - 1, free.end + 1)
        pts = points(sk, out, root)[k, 0, held.point]
        low = pts[:, 1] < c.planted_cm[0][held.point] + 3.0
        step = np.linalg.norm(np.diff(pts[:, [0, 2]], axis=0), axis=1)
        ankle = np.linalg.norm(np.diff(points(sk, out, root)[k, 0, 0][:, [0, 2]], axis=0), axis=1)
        return float(step[low[1:] & low[:-1]].sum()), ankle
    slid, ankle = run()
    original = targets._leave_upward
    try:
        targets._leave_upward = lambda *a, **kw: None
        slid_without, ankle_without = run()
    finally:
        targets._leave_upward = original
    assert slid < 0.3 and slid_without > 1.0
    assert (ankle <= ankle_without + BOUND + 1e-6).all()


def test_a_foot_is_not_held_where_its_leg_cannot_reach():
    # The body steps 45 cm aside in 0.4 s, stands there 1 s (the method's feet are planted
    # there: its own contacts), then comes to B 30 cm on. Steps from A's spot to B's, timed by
    # where the root passes over them, would hold A's spot 8.8 cm beyond the legs' reach for
    # over a second (a lunge neither clip has); the feet step to the method's contact instead,
    # and no plant is ever held out of reach.
    sk, rot, root, t0, t1 = glide_scene(distance=30.0, n=360, t0=60, t1=300)
    k = np.arange(len(root)).astype(float)
    turns = [t0, t0 + 48, t0 + 168, t1]
    root[:, 0] = np.interp(k, turns, [0.0, 45.0, 45.0, 0.0])
    root[:, 2] = np.interp(k, turns, [0.0, 0.0, 0.0, 30.0])
    c, plans = _plan((sk, rot, root, t0, t1))
    for li, phases in enumerate(plans):
        inner = c.inner[li][0]
        assert any(ph.kind == "plant" and ph.start <= inner.start + 1 and ph.end >= inner.end - 1 for ph in phases)
        for ph in (ph for ph in phases if ph.kind == "plant"):
            for j in range(ph.start, ph.end):
                ankle = ph.positions[j - ph.start] - (c.foot_rot[ph.start, li] @ c.toe_cm[li] if ph.point == 1 else 0.0)
                assert np.linalg.norm(ankle - c.hips_cm[j, li]) <= c.leg_cm[li] + 1e-6


def test_two_plants_held_by_different_points_leave_the_foot_time_to_fade_between_them():
    # The method's foot stands on its ball until frame 40, on its heel from frame 42, 3 cm on:
    # the two plants are too close to swing between, and held by different points. The
    # foot goes free between them for as long as the corrections take to fade, the first
    # plant giving up the frames (a one-frame change of held point would make the foot jump).
    from types import SimpleNamespace
    from lsopa_cli.finishing.contacts import Plant
    from lsopa_cli.finishing.plan import _join
    n = 80
    pts = np.zeros((n, 1, 2, 3))
    pts[:, 0, 0] = [0.0, 8.0, 0.0]
    pts[:, 0, 1] = [0.0, 2.0, 12.0]
    c = SimpleNamespace(points_cm=pts)
    ball = Plant(1, np.array([0.0, 2.0, 16.0]), 10, 41)            # 4 cm from where the method has it
    heel = Plant(0, np.array([0.0, 8.0, 3.0]), 42, 70)             # 3 cm from where the method has it
    phases = _join([ball, heel], c, 0, 10, 70, FPS, DEFAULT)
    assert _kinds(phases) == ["plant", "free", "plant"]
    free = phases[1]
    assert free.end - free.start >= fade_frames(4.0, FPS, DEFAULT)
    assert phases[0].end == free.start and phases[0].positions.shape[0] == phases[0].end - phases[0].start
    assert phases[2].start == 42
