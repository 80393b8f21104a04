"""The command line end to end on the shipped samples (click's CliRunner, in process)."""

from pathlib import Path

import bvhio
import numpy as np
import pytest
from click.testing import CliRunner
from scipy.spatial.transform import Rotation

from lsopa_cli.artifacts import read_artifact
from lsopa_cli.cli import main
from lsopa_cli.formats.bvh import read_bvh
from lsopa_cli.skeleton import joint_positions

SAMPLES = Path(__file__).resolve().parents[1] / "data_samples"
WALK, SWING = str(SAMPLES / "walk.bvh"), str(SAMPLES / "swing.bvh")


def run(*args):
    result = CliRunner().invoke(main, [str(a) for a in args])
    return result


@pytest.fixture(scope="module")
def blended(tmp_path_factory):
    d = tmp_path_factory.mktemp("blend")
    result = run("blend", WALK, SWING, "-o", d / "out.bvh", "--keep-artifacts", d / "art", "--quiet")
    assert result.exit_code == 0, result.output
    return d


def test_blend_frame_count_and_untouched_a(blended):
    out = read_bvh(blended / "out.bvh")
    a, b = read_bvh(WALK), read_bvh(SWING)
    # 15 model frames at 30 fps between A's last and B's first frame -> (15+1)*4 - 1 at 120 fps.
    assert out.n_frames == a.n_frames + 63 + b.n_frames
    assert out.fps == a.fps
    np.testing.assert_allclose(out.channel_values[: a.n_frames], a.channel_values, atol=1e-6)


def test_stages_by_hand_give_the_same_bytes_as_blend(blended, tmp_path):
    d = tmp_path
    assert run("ingest", WALK, "-o", d / "a.h5").exit_code == 0
    assert run("ingest", SWING, "-o", d / "b.h5").exit_code == 0
    assert run("init", d / "a.h5", d / "b.h5", "-o", d / "init.h5").exit_code == 0
    assert run("fit", d / "init.h5", "-o", d / "model.h5", "--quiet").exit_code == 0
    assert run("solve", d / "model.h5", "-o", d / "transition.h5").exit_code == 0
    assert run("refit", d / "transition.h5", "-o", d / "refit.h5", "--quiet").exit_code == 0
    assert run("export", d / "refit.h5", "-o", d / "out.bvh").exit_code == 0
    assert (d / "out.bvh").read_bytes() == (blended / "out.bvh").read_bytes()
    # The artifacts themselves are reproducible too: every group of each (the refit group
    # included, here the record of a skipped refit) holds the same arrays and attributes.
    for name, stage in (("model.h5", "fit"), ("transition.h5", "solve"), ("refit.h5", "refit")):
        mine = read_artifact(d / name, stage, "test")
        theirs = read_artifact(blended / "art" / name, stage, "test")
        assert set(mine.groups) == set(theirs.groups)
        for group in mine.groups:
            _same(mine[group], theirs[group], f"{name}/{group}")
    refit = read_artifact(d / "refit.h5", "refit", "test")["refit"]
    assert refit["skipped"] == 1 and "poses" in refit["reason"]


def _same(a: dict, b: dict, where: str) -> None:
    assert set(a) == set(b), where
    for key in a:
        if key == "source_path":            # where the file was read from differs, by design
            continue
        if isinstance(a[key], dict):
            _same(a[key], b[key], f"{where}/{key}")
        elif isinstance(a[key], np.ndarray):
            np.testing.assert_array_equal(a[key], b[key], err_msg=f"{where}/{key}")
        else:
            assert a[key] == b[key], f"{where}/{key}"


def test_export_reads_back_in_bvhio_with_our_joint_positions(blended):
    ours = read_bvh(blended / "out.bvh")
    mine = joint_positions(ours)
    container = bvhio.readAsBvh(str(blended / "out.bvh"))
    joints = [j for j, _, _ in container.Root.layout()]
    assert [j.Name for j in joints] == ours.skeleton.names
    # bvhio has no batch FK: compose its keyframes (float32 glm) by hand for a few frames.
    for f in (0, 300, 500, 540, 900):
        world = {}
        for j, joint in enumerate(joints):
            key = joint.Keyframes[f]
            q = key.Rotation
            r = Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix()
            local_pos = np.array(key.Position) if ours.skeleton.parents[j] < 0 else ours.skeleton.offsets[j]
            p = ours.skeleton.parents[j]
            if p < 0:
                world[j] = (r, local_pos)
            else:
                pr, pp = world[p]
                world[j] = (pr @ r, pp + pr @ local_pos)
            np.testing.assert_allclose(world[j][1], mine[f, j], atol=1e-3)


def test_transition_only_and_inspect(blended, tmp_path):
    result = run("export", blended / "art" / "refit.h5", "-o", tmp_path / "t.bvh", "--transition-only")
    assert result.exit_code == 0, result.output
    assert read_bvh(tmp_path / "t.bvh").n_frames == 63
    result = run("inspect", blended / "art" / "transition.h5")
    assert result.exit_code == 0
    # The default method (continuation) makes poses at A's rate: 63 frames of the samples' 24 joints.
    assert "lsopa.transition" in result.output and "rotations: float64 [63, 24, 3, 3]" in result.output
    assert "kind = poses" in result.output
    assert "sha256" in result.output


def test_methods_and_frames_options(blended, tmp_path):
    # The blend's model is a skipped fit (its method, continuation, uses none): a latent method
    # on it is one clear line naming the fit; fitted with a latent method's config, it solves.
    refused = run("solve", blended / "art" / "model.h5", "-o", tmp_path / "x.h5", "--method", "linear")
    assert refused.exit_code == 2 and "fit was skipped" in refused.output and "run fit again" in refused.output
    assert not (tmp_path / "x.h5").exists()
    cfg = tmp_path / "c.yaml"
    cfg.write_text("solve:\n  method: linear\nfit:\n  max_iter: 20\n")
    model = tmp_path / "model.h5"
    assert run("fit", blended / "art" / "init.h5", "-o", model, "--config", cfg, "--quiet").exit_code == 0
    for method in ("linear", "random"):
        result = run("solve", model, "-o", tmp_path / f"{method}.h5", "--method", method, "--frames", 8)
        assert result.exit_code == 0, result.output
    lin = read_artifact(tmp_path / "linear.h5", "solve", "t")["transition"]["latents"]
    rnd = read_artifact(tmp_path / "random.h5", "solve", "t")["transition"]["latents"]
    assert lin.shape == rnd.shape == (8, 3)
    assert not np.allclose(lin, rnd)


def test_a_pose_method_skips_the_fit_and_says_so(blended, tmp_path):
    # The default method (continuation) never reads the model: no fit ran, the model artifact says
    # why, inspect says so, and a blend prints no fit progress, only that it was skipped.
    model = read_artifact(blended / "art" / "model.h5", "fit", "t")["model"]
    assert model == {"skipped": 1, "reason": model["reason"]} and "continuation" in model["reason"]
    shown = run("inspect", blended / "art" / "model.h5")
    assert shown.exit_code == 0 and "model: skipped (method continuation" in shown.output
    r = run("blend", WALK, SWING, "-o", tmp_path / "o.bvh")
    assert r.exit_code == 0, r.output
    assert "fit: iteration" not in r.output and "fit: skipped (method continuation" in r.output
    r = run("blend", WALK, SWING, "-o", tmp_path / "l.bvh", "--method", "linear", "--config", _capped(tmp_path))
    assert r.exit_code == 0 and "fit: stopped after" in r.output and "fit: skipped" not in r.output


def _capped(tmp_path):
    cfg = tmp_path / "capped.yaml"
    cfg.write_text("fit:\n  max_iter: 20\nrefit:\n  max_iter: 10\n")
    return cfg


def test_wrong_artifact_kind_is_one_clear_line(blended, tmp_path):
    result = run("solve", blended / "art" / "init.h5", "-o", tmp_path / "t.h5")
    assert result.exit_code == 2
    assert "lsopa.init" in result.output and "lsopa fit" in result.output
    assert "Traceback" not in result.output
    assert not (tmp_path / "t.h5").exists()


def test_frames_below_one_is_rejected(tmp_path):
    result = run("blend", WALK, SWING, "-o", tmp_path / "o.bvh", "--frames", 0)
    assert result.exit_code == 2
    assert "--frames" in result.output
    assert not (tmp_path / "o.bvh").exists()


def test_b_at_another_frame_rate_is_resampled_to_a(tmp_path):
    """B declared at 60 fps (its 480 frames last 8 s) comes out at A's 120 fps: 959 frames."""
    result = run("blend", WALK, SWING, "-o", tmp_path / "o.bvh", "--fps-b", 60, "--quiet")
    assert result.exit_code == 0, result.output
    out = read_bvh(tmp_path / "o.bvh")
    assert out.fps == 120
    assert out.n_frames == 480 + 63 + 959


def test_leading_tpose_is_dropped_with_a_warning_or_kept(tmp_path):
    lines = Path(WALK).read_text().splitlines()
    motion = lines.index("MOTION")
    n = int(lines[motion + 1].split()[1])
    first = lines[motion + 3].split()
    tpose = " ".join(first[:3] + ["0"] * (len(first) - 3))    # root where frame 1 is, all angles 0
    lines[motion + 1] = f"Frames: {n + 1}"
    lines.insert(motion + 3, tpose)
    clip = tmp_path / "tpose.bvh"
    clip.write_text("\n".join(lines) + "\n")
    result = run("ingest", clip, "-o", tmp_path / "c.h5")
    assert result.exit_code == 0 and "T-pose" in result.output
    assert read_artifact(tmp_path / "c.h5", "ingest", "t")["clip"]["rotations"].shape[0] == n
    assert run("ingest", clip, "-o", tmp_path / "k.h5", "--keep-tpose").exit_code == 0
    assert read_artifact(tmp_path / "k.h5", "ingest", "t")["clip"]["rotations"].shape[0] == n + 1


def test_blend_warns_naming_the_frames_where_the_latent_path_leaves_the_data(tmp_path):
    import re

    import h5py

    # RI (seeded) wanders off the two windows' latents on the samples.
    r = run("blend", SAMPLES / "walk.bvh", SAMPLES / "swing.bvh", "--method", "random",
            "-o", tmp_path / "o.bvh", "--keep-artifacts", tmp_path / "art")
    assert r.exit_code == 0, r.output
    found = re.search(r"leaves the data at transition frame\(s\) ([0-9, -]+) of (\d+)", r.output)
    assert found, r.output
    named = set()
    for part in found.group(1).split(", "):
        lo, _, hi = part.partition("-")
        named.update(range(int(lo), int(hi or lo) + 1))
    with h5py.File(tmp_path / "art" / "transition.h5") as f:
        variance = f["transition/variance"][()]
    assert int(found.group(2)) == len(variance)
    assert named == set(np.flatnonzero(variance > 0.5) + 1) and named
