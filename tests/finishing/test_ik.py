"""Two-bone leg IK: reaches, keeps bone lengths and the knee's side, clamps, works on rotations."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lsopa_cli.body import Leg
from lsopa_cli.finishing.ik import SLACK, set_global_rotation, solve_leg, two_bone_ik
from lsopa_cli.skeleton import Skeleton, global_transforms


def _random_legs(n, seed=0):
    rng = np.random.default_rng(seed)
    hip = rng.normal(size=(n, 3)) * 20
    knee = hip + rng.normal(size=(n, 3)) * 25
    ankle = knee + rng.normal(size=(n, 3)) * 25
    return rng, hip, knee, ankle


def _side(hip, knee, ankle):
    """The knee's offset from the hip-ankle line."""
    u = (ankle - hip) / np.linalg.norm(ankle - hip, axis=-1, keepdims=True)
    return (knee - hip) - np.sum((knee - hip) * u, axis=-1, keepdims=True) * u


def test_reachable_targets_reached_lengths_and_knee_side_kept():
    rng, hip, knee, ankle = _random_legs(2000)
    l1 = np.linalg.norm(knee - hip, axis=1)
    l2 = np.linalg.norm(ankle - knee, axis=1)
    direction = rng.normal(size=(2000, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    # Distances strictly inside [|l1 - l2|, l1 + l2]: every target is reachable.
    dist = np.abs(l1 - l2) + (l1 + l2 - np.abs(l1 - l2)) * rng.uniform(0.02, 0.98, 2000)
    target = hip + direction * dist[:, None]
    res = two_bone_ik(hip, knee, ankle, target)
    assert res.reached.all()
    assert np.abs(res.ankle - target).max() < 1e-6
    assert np.abs(np.linalg.norm(res.knee - hip, axis=1) - l1).max() < 1e-9
    assert np.abs(np.linalg.norm(res.ankle - res.knee, axis=1) - l2).max() < 1e-9
    # The knee stays on the side it bent to: its new offset from the hip-target line points the
    # same way as the original offset from the hip-ankle line (the pole).
    before = _side(hip, knee, ankle)
    after = _side(hip, res.knee, res.ankle)
    assert (np.sum(before * after, axis=1) > 0).all()
    # And into the plane through hip, target and pole: no component out of it.
    normal = np.cross(target - hip, before)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    assert np.abs(np.sum((res.knee - hip) * normal, axis=1)).max() < 1e-8
    # The deltas are rotations, and they rebuild the new positions from the old bones.
    for m in (res.hip_delta, res.knee_delta):
        np.testing.assert_allclose(m @ np.swapaxes(m, 1, 2), np.broadcast_to(np.eye(3), m.shape), atol=1e-12)
        np.testing.assert_allclose(np.linalg.det(m), 1.0, atol=1e-12)
    np.testing.assert_allclose(hip + np.einsum("nij,nj->ni", res.hip_delta, knee - hip), res.knee, atol=1e-9)
    shin = np.einsum("nij,nj->ni", res.hip_delta @ res.knee_delta, ankle - knee)
    np.testing.assert_allclose(res.knee + shin, res.ankle, atol=1e-9)


def test_knee_turns_about_its_hinge_only():
    # The knee's change is a rotation about the normal of the leg's plane (a one-axis hinge).
    _, hip, knee, ankle = _random_legs(200, seed=1)
    target = hip + 0.8 * (ankle - hip) + 3.0
    res = two_bone_ik(hip, knee, ankle, target)
    normal = np.cross(knee - hip, ankle - knee)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", res.knee_delta, normal), normal, atol=1e-12)


def test_out_of_reach_clamps_with_the_leg_straight():
    hip = np.array([0.0, 90.0, 0.0])
    knee = np.array([0.0, 50.0, 8.0])
    ankle = np.array([0.0, 10.0, 0.0])
    l1, l2 = np.linalg.norm(knee - hip), np.linalg.norm(ankle - knee)
    target = np.array([30.0, -60.0, 40.0])          # about 160 cm away, the leg is about 82
    res = two_bone_ik(hip, knee, ankle, target)
    assert not res.reached
    toward = (target - hip) / np.linalg.norm(target - hip)
    np.testing.assert_allclose(res.ankle, hip + toward * (l1 + l2) * (1 - SLACK), atol=1e-9)
    thigh, shin = res.knee - hip, res.ankle - res.knee
    angle = np.degrees(np.arccos(np.dot(thigh, shin) / (l1 * l2)))
    assert angle < 0.5                                # straight but for the slack
    assert np.linalg.norm(thigh) == pytest.approx(l1, abs=1e-9)
    assert np.linalg.norm(shin) == pytest.approx(l2, abs=1e-9)
    assert np.dot(_side(hip, res.knee, res.ankle), [0, 0, 1]) > 0   # still bent forward, if barely
    # Too close (a thigh longer than the shin cannot fold the ankle onto the hip): clamped to
    # the shortest reach, |l1 - l2| plus the slack.
    knee2 = np.array([0.0, 40.0, 8.0])
    res2 = two_bone_ik(hip, knee2, ankle, hip + np.array([0.0, -1.0, 0.0]))
    m1, m2 = np.linalg.norm(knee2 - hip), np.linalg.norm(ankle - knee2)
    assert not res2.reached
    assert np.linalg.norm(res2.ankle - hip) == pytest.approx(abs(m1 - m2) + SLACK * (m1 + m2), abs=1e-9)


def test_straight_input_leg_bends_towards_the_pole():
    hip = np.array([[0.0, 90.0, 0.0]] * 2)
    knee = np.array([[0.0, 50.0, 0.0]] * 2)
    ankle = np.array([[0.0, 10.0, 0.0]] * 2)
    target = np.array([[0.0, 30.0, 0.0]] * 2)         # straight leg, pulled up 20 cm
    pole = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    res = two_bone_ik(hip, knee, ankle, target, pole=pole)
    np.testing.assert_allclose(res.ankle, target, atol=1e-9)
    assert res.knee[0, 2] > 10 and res.knee[1, 2] < -10
    np.testing.assert_allclose(res.knee[:, 0], 0.0, atol=1e-9)


# --- on a skeleton's local rotations ------------------------------------------------------------

def _skeleton():
    names = ["Hips", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "Spine"]
    parents = np.array([-1, 0, 1, 2, 3, 0])
    offsets = np.array([[0, 0, 0], [10, -5, 0], [0, -42, 0], [0, -42, 0], [0, -6, 12], [0, 20, 0]], float)
    channels = [("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")] + \
        [("Zrotation", "Xrotation", "Yrotation")] * 5
    return Skeleton(names, parents, offsets, channels, {4: np.array([0, 0, 4.0])}, 2.0)


def _motion(n=20, seed=3, yaw_deg=0.0):
    rng = np.random.default_rng(seed)
    rot = Rotation.from_rotvec(rng.normal(size=(n, 6, 3)) * 0.25).as_matrix()
    rot[:, 0] = Rotation.from_euler("y", yaw_deg, degrees=True).as_matrix() @ rot[:, 0]
    # Knee bent forward: thigh forward, shin back.
    rot[:, 1] = rot[:, 1] @ Rotation.from_euler("x", -30, degrees=True).as_matrix()
    rot[:, 2] = Rotation.from_euler("x", 50, degrees=True).as_matrix()
    root = np.column_stack([rng.normal(size=n), np.full(n, 40.0), np.linspace(0, 30, n)])
    return rot, root


LEG = Leg(1, 2, 3, 4, "left")


def test_solve_leg_reaches_and_touches_only_the_leg():
    sk = _skeleton()
    rot, root = _motion()
    g_rot, g_pos = global_transforms(sk, rot, root)
    targets = g_pos[:, 3] + np.array([3.0, 4.0, -2.0])       # file units
    mask = np.zeros(len(rot), dtype=bool)
    mask[5:15] = True
    new = solve_leg(sk, rot, root, LEG, targets, mask)
    n_rot, n_pos = global_transforms(sk, new, root)
    assert np.abs(n_pos[mask, 3] - targets[mask]).max() * sk.unit_cm < 1e-6
    # Frames outside the mask and joints outside hip/knee/ankle: bit for bit.
    assert np.array_equal(new[~mask], rot[~mask])
    for j in (0, 4, 5):
        assert np.array_equal(new[:, j], rot[:, j])
    # The foot keeps its global rotation, so the toe keeps its place relative to the ankle.
    np.testing.assert_allclose(n_rot[:, 3], g_rot[:, 3], atol=1e-12)
    np.testing.assert_allclose(n_pos[:, 4] - n_pos[:, 3], g_pos[:, 4] - g_pos[:, 3], atol=1e-9)
    # Bones keep their lengths (by construction of forward kinematics; checked anyway), and the
    # local rotations stay rotations.
    np.testing.assert_allclose(np.linalg.norm(n_pos[:, 2] - n_pos[:, 1], axis=1), 42.0, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(n_pos[:, 3] - n_pos[:, 2], axis=1), 42.0, atol=1e-9)
    np.testing.assert_allclose(new @ np.swapaxes(new, -1, -2), np.broadcast_to(np.eye(3), new.shape), atol=1e-12)
    # Without the foot fix, the foot turns with the shin.
    loose = solve_leg(sk, rot, root, LEG, targets, mask, keep_foot=False)
    assert np.array_equal(loose[:, 3], rot[:, 3])
    assert np.abs(global_transforms(sk, loose, root)[0][mask, 3] - g_rot[mask, 3]).max() > 1e-3


@pytest.mark.parametrize("yaw", [0.0, 180.0])
def test_solve_leg_straight_leg_bends_the_knee_forward(yaw):
    # A straight leg has no bending plane of its own; the knee must bend towards the
    # character's forward (its root's +Z), whichever way it faces.
    sk = _skeleton()
    n = 3
    rot = np.broadcast_to(np.eye(3), (n, 6, 3, 3)).copy()
    rot[:, 0] = Rotation.from_euler("y", yaw, degrees=True).as_matrix()
    root = np.zeros((n, 3))
    g_rot, g_pos = global_transforms(sk, rot, root)
    targets = g_pos[:, 3] + np.array([0.0, 15.0, 0.0])
    new = solve_leg(sk, rot, root, LEG, targets)
    n_pos = global_transforms(sk, new, root)[1]
    np.testing.assert_allclose(n_pos[:, 3], targets, atol=1e-9)
    forward = g_rot[0, 0, :, 2]
    knee_forward = np.dot(n_pos[:, 2] - n_pos[:, 1], forward)
    assert (knee_forward > 5).all()


def test_set_global_rotation_moves_children_rigidly():
    sk = _skeleton()
    rot, root = _motion(n=5)
    want = Rotation.from_euler("xyz", [10, 20, 30], degrees=True).as_matrix()
    new = set_global_rotation(sk, rot, 3, want, frames_mask=np.array([1, 1, 0, 1, 0], dtype=bool))
    g_rot = global_transforms(sk, new, root)[0]
    np.testing.assert_allclose(g_rot[[0, 1, 3], 3], np.broadcast_to(want, (3, 3, 3)), atol=1e-12)
    assert np.array_equal(new[[2, 4]], rot[[2, 4]])
    for j in (0, 1, 2, 4, 5):
        assert np.array_equal(new[:, j], rot[:, j])


def test_soft_reach_keeps_the_knee_from_snapping_out_of_full_extension():
    # A target sweeping in from beyond reach: the hard IK's knee leaves the line as sqrt(distance),
    # the soft one moves at most a few times as fast as the target.
    n = 400
    hip = np.zeros((n, 3))
    knee = np.tile([0.0, -40.0, 10.0], (n, 1))         # reach 82.5, the input ankle at 80
    ankle = np.tile([0.0, -80.0, 0.0], (n, 1))
    target = np.stack([np.zeros(n), np.linspace(-86.0, -76.0, n), np.zeros(n)], axis=1)
    step = 10.0 / (n - 1)
    hard = two_bone_ik(hip, knee, ankle, target)
    soft = two_bone_ik(hip, knee, ankle, target, soft=0.02)
    knee_speed = lambda r: np.linalg.norm(np.diff(r.knee, axis=0), axis=1).max() / step  # noqa: E731
    assert knee_speed(hard) > 8 * knee_speed(soft)
    assert knee_speed(soft) < 4.0
    # Far from full reach the soft IK is the exact one, and a target on the input ankle changes
    # nothing (the band never starts nearer than the input's own stretch).
    near = target[:, 1] > -76.5
    np.testing.assert_allclose(soft.ankle[near], target[near], atol=1e-9)
    assert soft.reached[near].all() and not soft.reached[0]
    straight = np.tile([0.0, -40.0, 0.5], (3, 1)), np.tile([0.0, -80.0, 0.0], (3, 1))
    same = two_bone_ik(np.zeros((3, 3)), straight[0], straight[1], straight[1], soft=0.02)
    np.testing.assert_allclose(same.knee, straight[0], atol=1e-9)


def test_solve_leg_knee_keeps_its_side_when_the_input_knee_flips():
    # A nearly straight input knee whose tiny bend flips sides from frame to frame (sideways,
    # as mocap noise does), and targets that need a real bend: solved frame by frame from its
    # own plane the knee would swing from one side to the other; solve_leg's knee bends forward
    # (the foot's way) on every frame and moves little between frames.
    sk = _skeleton()
    n = 40
    rot = np.broadcast_to(np.eye(3), (n, 6, 3, 3)).copy()
    side = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    rot[:, 1] = Rotation.from_euler("z", (1.0 * side)[:, None], degrees=True).as_matrix()
    rot[:, 2] = Rotation.from_euler("z", (-2.0 * side)[:, None], degrees=True).as_matrix()
    root = np.tile([0.0, 90.0, 0.0], (n, 1))
    g_rot, g_pos = global_transforms(sk, rot, root)
    targets = g_pos[:, 3] + np.array([0.0, 12.0, 0.0])
    mask = np.ones(n, dtype=bool)
    mask[0] = False                                   # the frame before: the real, unchanged one
    new = solve_leg(sk, rot, root, LEG, targets, mask)
    n_pos = global_transforms(sk, new, root)[1]
    np.testing.assert_allclose(n_pos[mask, 3], targets[mask], atol=1e-9)
    knee_forward = n_pos[mask, 2, 2] - n_pos[mask, 1, 2]           # +Z: where the toes point
    assert (knee_forward > 5).all()
    # It moves less from frame to frame than the input knee's own jitter does, and once it has
    # turned from the real frame's sideways knee to the foot's way, hardly at all.
    steps = np.linalg.norm(np.diff(n_pos[1:, 2], axis=0), axis=1)
    jitter = np.linalg.norm(np.diff(g_pos[1:, 2], axis=0), axis=1)
    assert steps.max() < 0.5 * jitter.min()
    assert steps[-10:].max() < 0.02 * jitter.min()
    # per frame, from the knee's own plane alone, the same targets swing the knee sideways
    alone = two_bone_ik(g_pos[mask, 1], g_pos[mask, 2], g_pos[mask, 3], targets[mask])
    assert np.abs(np.diff(alone.knee[:, 0])).max() * sk.unit_cm > 10


def test_a_swivel_moves_the_knee_about_the_hip_ankle_line_and_nothing_else():
    from lsopa_cli.finishing.ik import swivel_leg
    names = ["Hips", "UpLeg", "Leg", "Foot", "Toe"]
    parents = np.array([-1, 0, 1, 2, 3])
    offsets = np.array([[0, 0, 0], [10, -5, 0], [0, -42, 0], [0, -40, 0], [0, -6, 12]], float)
    sk = Skeleton(names, parents, offsets, [("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation",
                                             "Yrotation")] + [("Zrotation", "Xrotation", "Yrotation")] * 4,
                  {4: np.array([0, 0, 5.0])}, 1.0)
    leg = Leg(hip=1, knee=2, ankle=3, toe=4, side="left")
    n = 3
    rot = np.broadcast_to(np.eye(3), (n, 5, 3, 3)).copy()
    rot[:, 1] = Rotation.from_rotvec([-0.5, 0.1, 0.0]).as_matrix()
    rot[:, 2] = Rotation.from_rotvec([1.0, 0.0, 0.0]).as_matrix()
    root = np.zeros((n, 3))
    angles = np.array([0.0, 0.3, -0.6])
    out = swivel_leg(sk, rot, root, leg, angles)
    g0, p0 = global_transforms(sk, rot, root)
    g1, p1 = global_transforms(sk, out, root)
    np.testing.assert_array_equal(out[0], rot[0])                       # no angle: bit for bit
    np.testing.assert_allclose(p1[:, 3], p0[:, 3], atol=1e-9)           # the ankle stays
    np.testing.assert_allclose(g1[:, 3], g0[:, 3], atol=1e-12)          # the foot keeps its rotation
    np.testing.assert_allclose(p1[:, 4], p0[:, 4], atol=1e-9)           # and so the toe
    for f in (1, 2):
        axis = (p0[f, 3] - p0[f, 1]) / np.linalg.norm(p0[f, 3] - p0[f, 1])
        a, b = p0[f, 2] - p0[f, 1], p1[f, 2] - p0[f, 1]
        np.testing.assert_allclose(np.linalg.norm(b), 42.0, atol=1e-9)  # the thigh keeps its length
        ra, rb = a - (a @ axis) * axis, b - (b @ axis) * axis           # the knee's offset from the line
        angle = np.arctan2(np.cross(ra, rb) @ axis, ra @ rb)
        assert angle == pytest.approx(angles[f], abs=1e-9)
        assert a @ axis == pytest.approx(b @ axis, abs=1e-9)


def test_solve_leg_never_bends_a_knee_backwards_as_the_leg_straightens():
    # The input leg is hyperextended (its knee a little behind the hip-ankle line, as a decoded
    # pose can be), and the targets first need a clear bend, then stretch the leg nearly straight.
    # Solved from its own offset where little bend is needed, the knee would flip from the
    # front (where the first frames bend it) to the back within a frame; it must stay in front
    # and straighten steadily.
    sk = _skeleton()
    n = 60
    rot = np.broadcast_to(np.eye(3), (n, 6, 3, 3)).copy()
    rot[:, 1] = Rotation.from_euler("x", 4, degrees=True).as_matrix()     # thigh back
    rot[:, 2] = Rotation.from_euler("x", -8, degrees=True).as_matrix()    # shin forward
    root = np.tile([0.0, 90.0, 0.0], (n, 1))
    g_pos = global_transforms(sk, rot, root)[1]
    assert (_side(g_pos[:, 1], g_pos[:, 2], g_pos[:, 3])[:, 2] < -2).all()     # bent backwards
    down = np.linspace(70.0, 83.9, n)                 # hip-target distance; full reach 84
    targets = g_pos[:, 1] + down[:, None] * np.array([0.0, -1.0, 0.0])
    mask = np.ones(n, dtype=bool)
    mask[0] = False
    new = solve_leg(sk, rot, root, LEG, targets, mask)
    n_pos = global_transforms(sk, new, root)[1]
    np.testing.assert_allclose(n_pos[mask, 3], targets[mask], atol=1e-9)
    side = _side(n_pos[:, 1], n_pos[:, 2], n_pos[:, 3])[mask]
    assert (side[:, 2] > 0).all()
    assert (np.diff(side[:, 2]) < 0).all()
