"""The feet finishing step inside `lsopa blend` (export.feet), on a real pair whose unfinished
transition puts a foot under the floor."""

import numpy as np
from click.testing import CliRunner

from lsopa_cli.cli import main
from lsopa_cli.evaluation.metrics import foot_joints
from lsopa_cli.formats.bvh import read_bvh
from lsopa_cli.skeleton import joint_positions


def _blend(cmu, tmp_path, feet: bool):
    cfg = tmp_path / f"feet-{feet}.yaml"
    cfg.write_text(f"export:\n  feet: {'true' if feet else 'false'}\n")
    out = tmp_path / f"out-{feet}.bvh"
    done = CliRunner().invoke(main, ["blend", str(cmu / "13/13_29.amc"), str(cmu / "05/05_03.amc"),
                                     "-o", str(out), "--config", str(cfg), "--quiet"])
    assert done.exit_code == 0, done.output
    m = read_bvh(out)
    return m, joint_positions(m) * m.skeleton.unit_cm


def test_finished_feet_stay_on_the_ground_and_a_and_b_are_untouched(cmu, tmp_path):
    raw, p_raw = _blend(cmu, tmp_path, feet=False)
    fin, p_fin = _blend(cmu, tmp_path, feet=True)
    n_a, n_t = 4592, 63                       # 13_29 has 4592 frames; 15 model frames -> 63
    feet = foot_joints(fin.skeleton.names)
    ground = p_fin[:n_a, feet, 1].min()
    depth = lambda p: ground - p[n_a:n_a + n_t, feet, 1].min()      # noqa: E731
    assert depth(p_raw) > 2.0                 # the unfinished transition sinks a foot (5.8 cm)
    assert depth(p_fin) <= 0.01
    np.testing.assert_array_equal(fin.channel_values[:n_a], raw.channel_values[:n_a])
    np.testing.assert_array_equal(fin.channel_values[n_a + n_t:], raw.channel_values[n_a + n_t:])
    # Bone lengths hold in every finished frame (IK only turns joints).
    parents = fin.skeleton.parents
    bones = lambda p: np.linalg.norm(p[:, 1:] - p[:, parents[1:]], axis=2)   # noqa: E731
    np.testing.assert_allclose(bones(p_fin[n_a:n_a + n_t]), bones(p_raw[n_a:n_a + n_t]), atol=1e-3)


def test_a_skeleton_without_legs_is_blended_with_a_warning(tmp_path):
    """A figure with no hip-knee-ankle chain (a torso with arms) blends: its joint range and root
    are finished, its feet cannot be, and blend says so once."""
    from lsopa_cli.formats.bvh import write_bvh
    from lsopa_cli.formats.bvh import channels_from_motion
    from lsopa_cli.skeleton import Skeleton
    from scipy.spatial.transform import Rotation

    sk = Skeleton(["root", "spine", "arm", "hand"], np.array([-1, 0, 1, 2]),
                  np.array([[0, 0, 0], [0, 20, 0], [15, 0, 0], [25, 0, 0]], float),
                  [("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")]
                  + [("Zrotation", "Xrotation", "Yrotation")] * 3, {3: np.array([5.0, 0, 0])}, 1.0)
    paths = []
    for name, phase in (("a", 0.0), ("b", 1.0)):
        n = 300
        t = np.arange(n) / 120.0
        rot = np.broadcast_to(np.eye(3), (n, 4, 3, 3)).copy()
        for j, axis in ((1, [1, 0, 0]), (2, [0, 0, 1]), (3, [0, 1, 0])):
            wave = 0.6 * np.sin(2 * np.pi * (j * 0.7) * t + phase + j)
            rot[:, j] = Rotation.from_rotvec(np.outer(wave, axis)).as_matrix()
        root = np.zeros((n, 3))
        root[:, 1] = 100.0
        path = tmp_path / f"{name}.bvh"
        write_bvh(path, sk, channels_from_motion(sk, rot, root), 120.0)
        paths.append(path)
    out = tmp_path / "out.bvh"
    done = CliRunner().invoke(main, ["blend", str(paths[0]), str(paths[1]), "-o", str(out), "--quiet"])
    assert done.exit_code == 0, done.output
    assert done.output.count("has no legs") == 1
    assert read_bvh(out).n_frames == 300 + 63 + 300
