"""inertialization and dead_blending on motions whose answer is known, the quintic's properties,
and one real gap fill each."""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from lsopa_cli.formats.bvh import read_bvh
from lsopa_cli.transition.gap import Gap
from lsopa_cli.transition.methods import dead_blending, inertialization, slerp
from lsopa_cli.transition.methods.inertialization import quintic

SAMPLES = Path(__file__).resolve().parents[2] / "data_samples"
FPS = 120.0


def spinning(n_frames, w, v, start=0, rot0=None, root0=None):
    """Every joint turning at its own constant body-frame rate w [J, 3] (rad/s), the root moving
    at v [3] (units/s): frames start .. start + n_frames - 1."""
    t = (start + np.arange(n_frames)) / FPS
    rot0 = np.tile(np.eye(3), (len(w), 1, 1)) if rot0 is None else rot0
    rots = rot0[None] @ Rotation.from_rotvec((t[:, None, None] * w[None]).reshape(-1, 3)).as_matrix().reshape(
        n_frames, len(w), 3, 3)
    root = (np.zeros(3) if root0 is None else root0) + t[:, None] * v
    return rots, root


def gap_of(a, b, k, settings=None):
    skeleton = read_bvh(SAMPLES / "walk.bvh").skeleton       # only its shape matters here
    return Gap(skeleton, a[0], a[1], b[0], b[1], k, FPS, settings=settings)


def joints(n):
    rng = np.random.default_rng(3)
    return rng.normal(0, 1.0, (n, 3))


@pytest.mark.parametrize("k", [14, 63, 239])
def test_inertialization_between_still_ends_is_the_quintic_decay_of_the_difference(k):
    """A and B standing still in two poses: the target is B's pose, the offset starts as A's pose
    relative to it with no velocity, and decays as 1 - (10u^3 - 15u^4 + 6u^5) (the quintic with
    zero velocity and acceleration at both ends), u the fraction of the gap."""
    n_j = read_bvh(SAMPLES / "walk.bvh").skeleton.n_joints
    r_a, r_b = Rotation.from_rotvec(joints(n_j) * 0.6), Rotation.from_rotvec(-joints(n_j) * 0.4)
    a = (np.repeat(r_a.as_matrix()[None], 5, 0), np.repeat(np.array([[0.0, 90, 0]]), 5, 0))
    b = (np.repeat(r_b.as_matrix()[None], 5, 0), np.repeat(np.array([[40.0, 80, 10]]), 5, 0))
    rots, root = inertialization.fill(gap_of(a, b, k))
    u = np.arange(1, k + 1) / (k + 1)
    left = 1 - (10 * u**3 - 15 * u**4 + 6 * u**5)
    np.testing.assert_allclose(root, b[1][0] + left[:, None] * (a[1][0] - b[1][0]), atol=1e-9)
    offset = (r_b.inv() * r_a).as_rotvec()                                   # [J, 3]
    for i in (0, k // 3, k // 2, k - 1):
        got = (r_b.inv() * Rotation.from_matrix(rots[i])).as_rotvec()
        np.testing.assert_allclose(got, left[i] * offset, atol=1e-9)


@pytest.mark.parametrize("method", [inertialization, dead_blending])
def test_leaves_a_with_a_s_velocity_and_arrives_on_b_with_b_s(method):
    n_j = read_bvh(SAMPLES / "walk.bvh").skeleton.n_joints
    w_a, w_b = joints(n_j), -joints(n_j)[::-1] * 0.5
    v_a, v_b = np.array([140.0, 0.0, 10.0]), np.array([-30.0, 5.0, 60.0])
    a = spinning(20, w_a, v_a)
    # B elsewhere and in another pose: the transition has to cover the difference.
    b = spinning(20, w_b, v_b, rot0=Rotation.from_rotvec(joints(n_j) * 0.7).as_matrix(), root0=np.array([50.0, 4.0, 80.0]))
    k = 59
    rots, root = method.fill(gap_of(a, b, k))
    # Seams: the first frame is A's last moved on by one frame of A's velocity, the last is B's first
    # moved back by one of B's; what is left is second order (acceleration / fps^2).
    jump = np.abs(b[1][0] - a[1][-1]).max()
    np.testing.assert_allclose(root[0], a[1][-1] + v_a / FPS, atol=1e-3 * jump)
    np.testing.assert_allclose(root[-1], b[1][0] - v_b / FPS, atol=1e-3 * jump)
    rel_a = Rotation.from_matrix((np.swapaxes(a[0][-1], -1, -2) @ rots[0]).reshape(-1, 3, 3)).as_rotvec()
    rel_b = Rotation.from_matrix((np.swapaxes(rots[-1], -1, -2) @ b[0][0]).reshape(-1, 3, 3)).as_rotvec()
    np.testing.assert_allclose(rel_a, w_a / FPS, atol=2e-3)
    np.testing.assert_allclose(rel_b, w_b / FPS, atol=2e-3)
    # ... and in between it really travels from A's pose to B's (no frame stays on either).
    assert np.abs(root[k // 2] - a[1][-1]).max() > 0.2 * jump


def test_quintic_starts_with_the_offset_and_its_velocity_and_ends_at_rest():
    """Sampled on [0, t1] and fitted by a polynomial of degree 5 (exact for a quintic), its value
    and derivatives at both ends are read off the fit: x0, v0, 0 at the start, 0, 0, 0 at t1."""
    x0, v0, t1 = np.array([0.7, -2.0]), np.array([3.0, 5.0]), 0.4
    t = np.linspace(0.0, t1, 40)
    q = quintic(t, t1, x0, v0)
    for c in range(2):
        poly = np.polyfit(t, q[:, c], 5)
        at = lambda n, x, poly=poly: np.polyval(np.polyder(poly, n), x)  # noqa: E731
        np.testing.assert_allclose([at(0, 0), at(1, 0), at(2, 0)], [x0[c], v0[c], 0.0], atol=1e-6)
        np.testing.assert_allclose([at(0, t1), at(1, t1), at(2, t1)], 0.0, atol=1e-6)
    np.testing.assert_allclose(quintic(np.array([t1, 2 * t1]), t1, x0, v0), 0.0, atol=1e-12)   # stays there


def test_inertialization_decay_time_from_the_config():
    """solve.inertialization_s shorter than the gap: B's (run-back) pose is reached at that time."""
    n_j = read_bvh(SAMPLES / "walk.bvh").skeleton.n_joints
    a = spinning(20, joints(n_j), np.array([100.0, 0, 0]))
    b = spinning(20, np.zeros((n_j, 3)), np.zeros(3), root0=np.array([30.0, 0, 30.0]))   # B stands still
    k = 119                                                     # 1 s
    rots, root = inertialization.fill(gap_of(a, b, k, {"inertialization_s": 0.5}))
    after = np.arange(1, k + 1) / FPS >= 0.5
    np.testing.assert_allclose(root[after], np.broadcast_to(b[1][0], root[after].shape), atol=1e-9)
    assert np.abs(root[~after][-5] - b[1][0]).max() > 1e-4


def test_dead_blending_of_still_ends_is_a_smoothstep_slerp_and_its_decay_is_the_half_life():
    n_j = read_bvh(SAMPLES / "walk.bvh").skeleton.n_joints
    r_a, r_b = Rotation.from_rotvec(joints(n_j) * 0.5), Rotation.from_rotvec(-joints(n_j) * 0.3)
    a = (np.repeat(r_a.as_matrix()[None], 5, 0), np.repeat(np.array([[0.0, 90, 0]]), 5, 0))
    b = (np.repeat(r_b.as_matrix()[None], 5, 0), np.repeat(np.array([[40.0, 80, 10]]), 5, 0))
    k = 23
    rots, root = dead_blending.fill(gap_of(a, b, k))
    s = np.arange(1, k + 1) / (k + 1)
    w = 3 * s**2 - 2 * s**3
    for j in range(n_j):
        both = Rotation.from_matrix(np.stack([r_a.as_matrix()[j], r_b.as_matrix()[j]]))
        np.testing.assert_allclose(rots[:, j], Slerp([0, 1], both)(w).as_matrix(), atol=1e-9)
    np.testing.assert_allclose(root, (1 - w)[:, None] * a[1][0] + w[:, None] * b[1][0], atol=1e-9)
    # A moving at v, B still on A's last root: the root runs on by h/ln2 (1 - 2^(-t/h)) of v.
    h, v = 0.1, np.array([100.0, 0.0, 0.0])
    a2 = (a[0], np.array([[0.0, 90, 0]]) + (np.arange(5) - 4)[:, None] / FPS * v)
    b2 = (a[0], np.repeat(a2[1][-1:], 5, 0))
    _, root2 = dead_blending.fill(gap_of(a2, b2, k, {"dead_blending_half_life_s": h}))
    t = np.arange(1, k + 1) / FPS
    carried = h / np.log(2) * (1 - 2.0 ** (-t / h))
    np.testing.assert_allclose(root2[:, 0], (1 - w) * carried * v[0], atol=1e-6)


@pytest.mark.parametrize("method", ["inertialization", "dead_blending"])
def test_real_gap_fill_meets_both_ends_and_beats_slerp(method, cmu):
    """02_01 (a walk), 0.5 s cut from its middle: the method's frames meet A and B with no jump
    larger than the walk's own largest frame step, and follow the cut frames more closely than
    the slerp baseline does."""
    from lsopa_cli.formats.asfamc import load_asfamc
    from lsopa_cli.skeleton import global_transforms
    take = load_asfamc(cmu / "02" / "02_01.amc")
    c, k = 170, 59
    gap = Gap(take.skeleton, take.rotations[:c], take.root_positions[:c], take.rotations[c + k:],
              take.root_positions[c + k:], k, FPS)
    sk = take.skeleton

    def cm(rots, root):
        return global_transforms(sk, rots, root)[1] * sk.unit_cm

    truth = cm(take.rotations, take.root_positions)
    own_step = np.linalg.norm(np.diff(truth, axis=0), axis=-1).max()
    rots, root = __import__(f"lsopa_cli.transition.methods.{method}", fromlist=["fill"]).fill(gap)
    made = np.concatenate([truth[c - 1: c], cm(rots, root), truth[c + k: c + k + 1]])
    assert np.linalg.norm(np.diff(made, axis=0), axis=-1).max() < own_step
    err = np.linalg.norm(made[1:-1] - truth[c: c + k], axis=-1).mean()
    err_slerp = np.linalg.norm(cm(*slerp.fill(gap)) - truth[c: c + k], axis=-1).mean()
    assert err < err_slerp


def test_offsets_near_a_half_turn_are_unwrapped_before_they_are_differenced():
    from lsopa_cli.transition.methods.ends import unwrap_towards
    z = np.array([0.0, 0.0, 1.0])
    before = (np.pi - 0.01) * z
    after = Rotation.from_rotvec((np.pi + 0.01) * z).as_rotvec()            # the log flips side
    assert np.linalg.norm(after - before) > 6.0
    np.testing.assert_allclose(unwrap_towards(after[None], before[None])[0], (np.pi + 0.01) * z, atol=1e-9)
