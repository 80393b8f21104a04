"""The shipped samples are exactly what the generator makes, and look like what they claim."""

from pathlib import Path

import numpy as np

from lsopa_cli.formats.bvh import read_bvh
from lsopa_cli.samples import generate
from lsopa_cli.skeleton import joint_positions

SAMPLES = Path(__file__).resolve().parents[1] / "data_samples"


def test_generator_reproduces_the_committed_samples(tmp_path):
    for path in generate(tmp_path):
        assert path.read_bytes() == (SAMPLES / path.name).read_bytes(), path.name


def test_walk_walks_and_swing_stays_put():
    walk, swing = read_bvh(SAMPLES / "walk.bvh"), read_bvh(SAMPLES / "swing.bvh")
    pw, ps = joint_positions(walk) * walk.skeleton.unit_cm, joint_positions(swing) * swing.skeleton.unit_cm
    travel = np.linalg.norm(pw[-1, 0, [0, 2]] - pw[0, 0, [0, 2]])
    assert 400 < travel < 600                      # ~1.25 m/s for 4 s
    assert np.linalg.norm(ps[-1, 0, [0, 2]] - ps[0, 0, [0, 2]]) < 1.0
    for p in (pw, ps):                             # feet on the ground, never below it
        lowest = p[..., 1].min(axis=1)
        assert lowest.min() > -1.0 and lowest.max() < 3.0
    # The swing's hands hang below the hips at address and rise well above them in the swing.
    names = swing.skeleton.names
    hand, hip = names.index("lwrist"), names.index("root")
    assert ps[0, hand, 1] < ps[0, hip, 1] - 5
    assert ps[:, hand, 1].max() > ps[0, hand, 1] + 25
    assert ps[:, hand, 1].max() > ps[0, hip, 1] + 15
