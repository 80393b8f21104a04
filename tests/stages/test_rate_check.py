"""A frame rate twice too high, caught from the motion (lsopa_cli/rate_check.py): the steps'
swings are quicker than a leg swings. Tested on every real take at its true rate (no warning), on
the two 60 fps salsa takes read at their headers' 120 (the warning), and on the option the warning
names in each command."""

from __future__ import annotations

import glob
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from lsopa_cli.body import legs
from lsopa_cli.cli import main
from lsopa_cli.rate_check import SWING, double_rate_warning, swing_time_s
from lsopa_cli.setup_frames import leading_setup_frames
from lsopa_cli.skeleton import global_transforms
from take_heads import head_file, take_head

HEAD = 1200        # frames read per take: 10 s at 120 fps (20 s at 60), enough steps for a verdict
TRUE_60 = {"60/60_12.amc", "60/60_12.bvh", "daz/salsa_10.bvh"}     # CMU salsa: recorded at 60 fps


def _feet(motion) -> tuple[np.ndarray, float]:
    rot, pos = global_transforms(motion.skeleton, motion.rotations, motion.root_positions)
    pos = pos * motion.skeleton.unit_cm
    start = leading_setup_frames(pos, rot[:, 0])
    return pos[start:, [leg.ankle for leg in legs(motion.skeleton)]], motion.fps


def _takes() -> list[str]:
    root = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "cmu"
    names = [str(Path(p).relative_to(root)) for p in glob.glob(str(root / "*" / "*.bvh"))]
    names += [str(Path(p).relative_to(root)) for p in glob.glob(str(root / "*" / "*.amc"))
              if (Path(p).parent / f"{Path(p).parent.name}.asf").is_file()]
    return sorted(names)


@pytest.mark.parametrize("name", _takes() or ["(no data)"])
def test_no_real_take_at_its_true_rate_gets_the_warning(cmu, name):
    fps = 60.0 if name in TRUE_60 else 120.0
    feet, rate = _feet(take_head(cmu / name, HEAD, fps=fps))
    assert rate == fps
    assert double_rate_warning(feet, rate, "--fps") is None, swing_time_s(feet, rate)


@pytest.mark.parametrize("name", ["60/60_12.bvh", "daz/salsa_10.bvh"])
def test_a_60_fps_take_read_at_120_gets_the_warning(cmu, name):
    feet, rate = _feet(take_head(cmu / name, HEAD))          # the header's 120 fps
    assert rate == 120.0
    swing, n = swing_time_s(feet, rate)
    assert n >= SWING.min_swings and swing < SWING.short_swing_s
    # The same steps at the true rate take twice as long: over the threshold.
    assert 2 * swing > SWING.short_swing_s and double_rate_warning(feet, 60.0, "--fps") is None
    text = double_rate_warning(feet, rate, "--fps-b")
    assert "twice" in text and "give --fps-b 60" in text


def test_too_few_steps_get_no_verdict():
    t = np.arange(240) / 120.0
    feet = np.zeros((240, 1, 3))
    feet[:, 0, 0] = 20.0 * np.floor(t * 8)                        # 8 jumps a second: 16 "steps"
    feet[:, 0, 1] = 5.0 * (t * 8 % 1 < 0.5)
    swing, n = swing_time_s(feet[:20], 120.0)
    assert n < SWING.min_swings and double_rate_warning(feet[:20], 120.0, "--fps") is None


def test_the_warning_names_each_commands_option(cmu, tmp_path):
    """`lsopa ingest` says --fps; `lsopa blend` says --fps-a or --fps-b, for the clip it is
    about, in the motion check and in the header-rate note alike."""
    salsa = str(head_file(cmu / "daz" / "salsa_10.bvh", 700))        # 5.8 s at 120 fps: 14 steps
    runner = CliRunner()
    res = runner.invoke(main, ["ingest", salsa, "-o", str(tmp_path / "s.h5")])
    assert res.exit_code == 0, res.output
    line = [ln for ln in res.output.splitlines() if "twice" in ln]
    assert len(line) == 1 and "give --fps 60" in line[0]
    out = tmp_path / "out.bvh"
    res = runner.invoke(main, ["blend", str(head_file(cmu / "60" / "60_12.bvh", 700)), salsa, "-o", str(out),
                               "--frames", "15", "--quiet"])
    assert res.exit_code == 0, res.output
    twice = [ln for ln in res.output.splitlines() if "twice" in ln]
    assert any("60_12.bvh" in ln and "give --fps-a 60" in ln for ln in twice), twice
    assert any("salsa_10.bvh" in ln and "give --fps-b 60" in ln for ln in twice), twice
    header = [ln for ln in res.output.splitlines() if "CMU recorded trial 60_12" in ln]
    assert header and "--fps-a 60" in header[0] and "--fps " not in header[0].replace("--fps-a", "")
