"""The issue's acceptance checks on real CMU takes: walk -> punch, walk -> dance, kick -> kick."""

import numpy as np
import pytest

from lsopa_cli.config import load_config
from lsopa_cli.formats.asfamc import load_asfamc
from lsopa_cli.formats.bvh import read_bvh
from lsopa_cli.pipeline import blend
from lsopa_cli.skeleton import joint_positions

PAIRS = [("02/02_01.amc", "02/02_05.amc"), ("05/05_01.amc", "05/05_02.amc"), ("11/11_01.bvh", "10/10_01.bvh")]
SETUP_FRAMES = {"11/11_01.bvh": 8, "10/10_01.bvh": 8}   # T-pose + ease-in of the DAZ conversions


def _steps(positions):
    """Largest joint displacement from each frame to the next [F-1]."""
    return np.linalg.norm(np.diff(positions, axis=0), axis=2).max(axis=1)


@pytest.mark.parametrize("a_name, b_name", PAIRS)
def test_blend_real_takes(tmp_path, cmu, a_name, b_name):
    out = tmp_path / "out.bvh"
    counts = blend(cmu / a_name, cmu / b_name, out, load_config(None), quiet=True)
    result = read_bvh(out)
    load = (lambda p: load_asfamc(p)) if a_name.endswith(".amc") else read_bvh
    a, b = load(cmu / a_name), load(cmu / b_name)
    a_frames = a.n_frames - SETUP_FRAMES.get(a_name, 0)
    b_frames = b.n_frames - SETUP_FRAMES.get(b_name, 0)
    n_t = counts["transition"]
    assert n_t == 63                                           # (15 + 1) * 120 / 30 - 1
    assert result.n_frames == a_frames + n_t + b_frames
    assert result.fps == a.fps

    unit = result.skeleton.unit_cm
    pos = joint_positions(result) * unit
    if a.channel_values is not None:
        # BVH input: A's channel values come back verbatim (to print precision).
        np.testing.assert_allclose(result.channel_values[:a_frames],
                                   a.channel_values[SETUP_FRAMES.get(a_name, 0):], atol=1e-6)
    else:
        truth = joint_positions(a) * a.skeleton.unit_cm
        assert np.abs(pos[:a_frames] - truth).max() < 0.01     # cm

    steps = _steps(pos)
    inside = max(steps[: a_frames - 1].max(), steps[a_frames + n_t:].max())
    seam_in = steps[a_frames - 1]                              # A's last -> first transition frame
    seam_out = steps[a_frames + n_t - 1]                       # last transition frame -> B's first
    assert seam_in <= inside and seam_out <= inside, (seam_in, seam_out, inside)
    # Inside the transition the pose may move somewhat faster than either clip (0.5 s to get from
    # a walk to a punch stance), but not wildly: measured 1.1x on 02_01 -> 02_05.
    assert steps[a_frames - 1: a_frames + n_t].max() <= 1.5 * inside
