"""The BVH writer's bytes and channels_from_motion's angles did not change when both were made
faster (direct formatting instead of three regular-expression passes; the Euler continuity
solved with cumulative sums instead of a loop over frames).

The sha256 values below were computed ONCE from the writer at commit d36f193 (before the
change), by writing these same inputs; they are not computed by the code under test.
"""

import hashlib

import numpy as np
import pytest

from lsopa_cli.formats.asfamc import load_asfamc
from lsopa_cli.formats.bvh import channels_from_motion, read_bvh, write_bvh

SAMPLES = "data_samples"


def edge_values(skeleton, seed=0):
    """Values over 13 decades plus the cases the formatting must get right: -0, numbers that
    print as -0.000000, halves of the last decimal, round numbers, 99.9999995 (carries)."""
    rng = np.random.default_rng(seed)
    C = sum(len(c) for c in skeleton.channels)
    v = rng.standard_normal((40, C)) * np.logspace(-8, 5, C)
    special = [0.0, -0.0, 1e-7, -1e-7, -4.9999e-7, -5e-7, 5e-7, -5.000001e-7, 0.5, -0.5, 2.5e-6,
               -2.5e-6, 123456.5, -100.0, 1e5, -1e-12, 0.0000015, -0.0000015, 10.0, -10.0, 99.9999995]
    flat = v.ravel()
    flat[:len(special)] = special
    return flat.reshape(v.shape)


def sha_of_write(tmp_path, skeleton, values, fps, precision=6):
    path = tmp_path / "x.bvh"
    write_bvh(path, skeleton, values, fps, precision=precision)
    return hashlib.sha256(path.read_bytes()).hexdigest()


PINNED = {
    "walk": "29e02db972e6a64976baf8ef47f33059b790684328f186c292600ee0cfae4900",
    "swing": "2616e29e4e5fb2fea485f26df35a5bc2ed259a734b4b8091d058098ebc79cef2",
    "walk recomputed, previous": "7f21637e033e94dfa96eb2210d46c53a280ebc9e1633ef40630cd95d14d48e66",
    ("edge", 6): "4b24bc1228059caeae2b3b7815988244afef81182d9e6a91fb316b32ec55959a",
    ("edge", 3): "4ab1e8ce365e43a068923bf489dd73deaab3cd7ba2295b64c3327105aca333e9",
    ("edge", 0): "66311817a6926e5dc3e821887d774b9d543f7f4332643b3aa377c55adf8d9fbd",
    ("edge", 9): "61d9af2d5088fa5cd36e248b7fe31a56bad0909753d1d175a82e06b56856b553",
    "02/02_01.amc": "becdf45edfaa4a05ce8e91911771ea5f3b0a1c2546c4acca343ec105264efdff",
    "11/11_01.bvh": "9baefaf47b6e43d0f6831cbbfc0748498be19db6e1b249e512bb02eacc7261f7",
    "10/10_01.bvh": "810b368890aa212a834e3cb01bd069b787ec6da7ca1b1092111fa3f72b99bcf3",
}


def test_samples_written_as_before(tmp_path):
    walk = read_bvh(f"{SAMPLES}/walk.bvh")
    swing = read_bvh(f"{SAMPLES}/swing.bvh")
    assert sha_of_write(tmp_path, walk.skeleton, walk.channel_values, walk.fps) == PINNED["walk"]
    assert sha_of_write(tmp_path, swing.skeleton, swing.channel_values, swing.fps) == PINNED["swing"]
    # the AMC sample is the same motion: its channels, recomputed from rotations, print the same
    amc = load_asfamc(f"{SAMPLES}/walk.amc", f"{SAMPLES}/walk.asf")
    ch = channels_from_motion(amc.skeleton, amc.rotations, amc.root_positions)
    assert sha_of_write(tmp_path, amc.skeleton, ch, amc.fps) == PINNED["walk"]
    # continuity from a previous row 170 degrees away: every frame unwrapped and re-chosen
    ch = channels_from_motion(walk.skeleton, walk.rotations, walk.root_positions,
                              previous=walk.channel_values[0] + 170.0)
    assert sha_of_write(tmp_path, walk.skeleton, ch, walk.fps) == PINNED["walk recomputed, previous"]


@pytest.mark.parametrize("precision", [6, 3, 0, 9])
def test_edge_values_written_as_before(tmp_path, precision):
    walk = read_bvh(f"{SAMPLES}/walk.bvh")
    sha = sha_of_write(tmp_path, walk.skeleton, edge_values(walk.skeleton), 30.0, precision)
    assert sha == PINNED[("edge", precision)]


@pytest.mark.parametrize("take", ["02/02_01.amc", "11/11_01.bvh", "10/10_01.bvh"])
def test_real_takes_written_as_before(tmp_path, cmu, take):
    m = load_asfamc(cmu / take) if take.endswith(".amc") else read_bvh(cmu / take)
    ch = channels_from_motion(m.skeleton, m.rotations, m.root_positions)
    assert sha_of_write(tmp_path, m.skeleton, ch, m.fps) == PINNED[take]


def frame_rule_loop(angles, alt, prev):
    """The continuity rule frame by frame, as the docstring of channels_from_motion states it."""
    out = angles.copy()
    for f in range(len(angles)):
        a = angles[f].copy()
        if prev is not None:
            b = a.copy()
            b[alt] = a[alt] * [1.0, -1.0, 1.0] + 180.0
            a = a + 360.0 * np.round((prev - a) / 360.0)
            b = b + 360.0 * np.round((prev - b) / 360.0)
            take_b = alt & (np.abs(b - prev).sum(1) < np.abs(a - prev).sum(1))
            a = np.where(take_b[:, None], b, a)
        out[f] = prev = a
    return out


@pytest.mark.parametrize("seed", range(4))
def test_continuity_equals_the_frame_by_frame_rule(seed):
    """Random walks of Euler angles with jumps, exact 180-degree steps (ties) and gimbal-like
    middle angles: the vectorised solution equals the loop exactly."""
    from lsopa_cli.formats.bvh import _continuous

    rng = np.random.default_rng(seed)
    F, J = 300, 6
    steps = rng.normal(0, 20, (F, J, 3))
    steps[rng.random((F, J, 3)) < 0.03] = 180.0           # exact half turns: ties in round()
    steps[rng.random((F, J, 3)) < 0.02] += 170.0
    angles = np.cumsum(steps, axis=0)
    angles = (angles + 180.0) % 360.0 - 180.0             # what as_euler returns: wrapped
    angles[rng.random((F, J)) < 0.05, 1] = 90.0           # middle angle at the gimbal edge
    alt = np.array([True, True, True, False, True, False])
    for prev in (None, rng.uniform(-400, 400, (J, 3))):
        expect = frame_rule_loop(angles, alt, prev)
        assert np.array_equal(_continuous(angles, alt, prev), expect)


def test_channels_from_motion_reproduces_rotations():
    walk = read_bvh(f"{SAMPLES}/walk.bvh")
    ch = channels_from_motion(walk.skeleton, walk.rotations, walk.root_positions)
    from lsopa_cli.formats.bvh import motion_from_channels
    rot, root = motion_from_channels(walk.skeleton, ch)
    np.testing.assert_allclose(rot, walk.rotations, atol=1e-9)
    np.testing.assert_allclose(root, walk.root_positions, atol=0)
