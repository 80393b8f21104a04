"""The method registry end to end: every method through `lsopa blend`, and same bytes whatever
the BLAS thread settings."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from lsopa_cli.artifacts import read_artifact
from lsopa_cli.cli import main
from lsopa_cli.config import load_config
from lsopa_cli.formats.bvh import read_bvh
from lsopa_cli.motion_ops import heading
from lsopa_cli.transition import methods

SAMPLES = Path(__file__).resolve().parents[2] / "data_samples"
WALK, SWING = SAMPLES / "walk.bvh", SAMPLES / "swing.bvh"


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def assert_b_is_a_rigid_copy(out, b, start):
    """B's frames in the output: the same local joint rotations, the root heights moved by one
    constant (B stands on A's ground), and the root's ground track turned by one yaw and moved."""
    got_rot, got_pos = out.rotations[start:], out.root_positions[start:]
    assert len(got_rot) == b.n_frames
    np.testing.assert_allclose(got_rot[:, 1:], b.rotations[:, 1:], atol=1e-5)
    lift = got_pos[:, 1] - b.root_positions[:, 1]
    np.testing.assert_allclose(lift, lift[0], atol=1e-4)
    yaw = heading(got_rot[:, 0]) - heading(b.rotations[:, 0])
    yaw = np.angle(np.exp(1j * (yaw - yaw[0])))
    assert np.abs(yaw).max() < 1e-4
    c, s = np.cos(heading(got_rot[0, 0]) - heading(b.rotations[0, 0])), np.sin(heading(got_rot[0, 0]) - heading(b.rotations[0, 0]))
    d_in = b.root_positions[:, [2, 0]] - b.root_positions[0, [2, 0]]
    d_out = got_pos[:, [2, 0]] - got_pos[0, [2, 0]]
    turned = np.stack([c * d_in[:, 0] - s * d_in[:, 1], s * d_in[:, 0] + c * d_in[:, 1]], axis=1)
    np.testing.assert_allclose(d_out, turned, atol=1e-3)


@pytest.mark.parametrize("method", methods.NAMES)
def test_every_method_blends_with_a_untouched_and_b_rigid(method, tmp_path, capped_config):
    # the fits capped (a latent method's): how each method's frames join A and B is under test
    result = run("blend", WALK, SWING, "-o", tmp_path / "out.bvh", "--method", method,
                 "--keep-artifacts", tmp_path / "art", "--config", capped_config())
    assert result.exit_code == 0, result.output
    # The progress lines name the refit's outcome, skipped for a pose method.
    assert ("refit: skipped" in result.output) != methods.get(method).uses_model
    out, a, b = read_bvh(tmp_path / "out.bvh"), read_bvh(WALK), read_bvh(SWING)
    assert out.n_frames == a.n_frames + 63 + b.n_frames
    np.testing.assert_allclose(out.channel_values[: a.n_frames], a.channel_values, atol=1e-6)
    assert_b_is_a_rigid_copy(out, b, a.n_frames + 63)
    trans = read_artifact(tmp_path / "art" / "refit.h5", "refit", "t")
    assert trans["transition"]["method"] == method
    if methods.get(method).uses_model:
        assert trans["transition"]["kind"] == "latents" and trans["refit"]["skipped"] == 0
    else:
        assert trans["transition"]["kind"] == "poses" and trans["refit"]["skipped"] == 1
        assert trans["transition"]["rotations"].shape[0] == 63


def test_config_accepts_every_registered_method_and_shows_the_default(tmp_path):
    for name in methods.NAMES:
        cfg = tmp_path / f"{name}.yaml"
        cfg.write_text(f"solve:\n  method: {name}\n")
        assert load_config(cfg)["solve"]["method"] == name
    bad = tmp_path / "bad.yaml"
    bad.write_text("solve:\n  method: nosuch\n")
    result = run("config", "--config", bad)
    assert result.exit_code == 2 and "solve.method" in result.output
    result = run("config", "--stage", "solve")
    assert result.exit_code == 0
    assert f'"method":"{load_config(None)["solve"]["method"]}"' in result.output


@pytest.mark.parametrize("method", [None, "lsopa"])
def test_same_bytes_whatever_the_blas_threads(method, tmp_path, capped_config):
    """The default method and the paper's (which uses the fit and the refit): OPENBLAS_NUM_THREADS
    unset, 1 and 2 give the same file. The fits are capped: every BLAS call of the fit, the
    solve and the refit still runs, a few iterations each instead of thousands."""
    config = capped_config()
    outputs = []
    for threads in (None, "1", "2"):
        env = {k: v for k, v in os.environ.items()
               if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "LSOPA_BLAS_THREADS")}
        if threads is not None:
            env["OPENBLAS_NUM_THREADS"] = env["OMP_NUM_THREADS"] = threads
        out = tmp_path / f"out-{threads}.bvh"
        cmd = [sys.executable, "-m", "lsopa_cli", "blend", str(WALK), str(SWING), "-o", str(out), "--quiet",
               "--config", str(config)]
        if method:
            cmd += ["--method", method]
        done = subprocess.run(cmd, env=env, capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        outputs.append(out.read_bytes())
    assert outputs[0] == outputs[1] == outputs[2]
