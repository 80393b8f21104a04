"""The motion graph of long transitions (transition/motion_graph.py) on constructed motion, the
length from which the default method uses it, and the --library graph's cache."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from lsopa_cli.formats.bvh import read_bvh
from lsopa_cli.skeleton import Skeleton, global_transforms
from lsopa_cli.transition import motion_graph as mg
from lsopa_cli.transition.gap import Gap
from lsopa_cli.transition.methods import continuation, hermite
from lsopa_cli.transition.rotations import exp

SAMPLES = Path(__file__).resolve().parents[2] / "data_samples"
FPS = 30.0
PERIOD = 24          # frames of one cycle of the constructed motion


def _skeleton():
    names = ["hips", "thigh", "shin", "foot", "arm", "hand"]
    parents = np.array([-1, 0, 1, 2, 0, 4])
    offsets = np.array([[0, 0, 0], [10, -5, 0], [0, -40, 0], [0, -40, 0], [-15, 50, 0], [0, -30, 0]], float)
    rot = ("Zrotation", "Xrotation", "Yrotation")
    channels = [("Xposition", "Yposition", "Zposition") + rot] + [rot] * 5
    return Skeleton(names, parents, offsets, channels)


def _periodic(frames, phase=0):
    """A swing of the leg and the arm, one cycle every PERIOD frames, the root in place."""
    t = (np.arange(frames) + phase) * 2 * np.pi / PERIOD
    v = np.zeros((frames, 6, 3))
    v[:, 1, 0] = 0.6 * np.sin(t)
    v[:, 2, 0] = 0.4 * (1 + np.sin(t - 1.0))
    v[:, 4, 0] = -0.5 * np.sin(t)
    v[:, 5, 2] = 0.3 * np.cos(t)
    root = np.zeros((frames, 3))
    root[:, 1] = 90.0
    return exp(v), root


def _gap(n_frames, a_frames=3 * PERIOD + 5, b_phase=None):
    """A: a_frames of the cycle; B: the cycle from b_phase (by default the phase A reaches after
    the gap, so a path of real frames can join them)."""
    b_phase = (a_frames - 1 + n_frames + 1) % PERIOD if b_phase is None else b_phase
    a_rot, a_root = _periodic(a_frames)
    b_rot, b_root = _periodic(3 * PERIOD, phase=b_phase)
    return Gap(_skeleton(), a_rot, a_root, b_rot, b_root, n_frames, FPS)


def test_a_periodic_motion_loops_through_real_frames_with_smooth_joins():
    gap = _gap(59)                                            # 2 s between A's last and B's first
    g = mg.build_graph(gap)
    found = mg.find_path(g, 59, np.zeros((59, 3)), int(round(mg.PARAMS.bridge_s * FPS)))
    assert found is not None
    nodes, _ = found
    assert (nodes >= 0).all()                                 # no bridge: real frames only
    # A's last frame has no next: the path starts by jumping back into the cycle (a loop), not
    # by cutting to B's first frame.
    assert nodes[0] != g.b_first and g.frame_of[nodes[0]] > 0
    rots, root = mg.fill(gap, hermite.fill)
    assert rots.shape == (59, 6, 3, 3)
    # Every frame is one of the cycle's own poses (a jump between equal phases leaves no offset).
    cycle, _ = _periodic(PERIOD)
    err = np.abs(rots[:, None] - cycle[None]).max(axis=(2, 3, 4)).min(axis=1)
    assert err.max() < 1e-6
    # Joins continuous in position and velocity: the joints' steps and their changes from A's
    # last frame through the transition into B's first stay within the clips' own.
    sk = gap.skeleton
    seq = global_transforms(sk, np.concatenate([gap.a_rotations[-2:], rots, gap.b_rotations[:2]]),
                            np.concatenate([gap.a_root[-2:], root, gap.b_root[:2]]))[1]
    own = global_transforms(sk, cycle, np.zeros((PERIOD, 3)))[1]
    own = np.concatenate([own, own[:3]])
    step, own_step = np.diff(seq, axis=0), np.diff(own, axis=0)
    assert np.linalg.norm(step, axis=-1).max() <= 1.05 * np.linalg.norm(own_step, axis=-1).max()
    acc, own_acc = np.diff(step, axis=0), np.diff(own_step, axis=0)
    assert np.linalg.norm(acc, axis=-1).max() <= 1.05 * np.linalg.norm(own_acc, axis=-1).max()


def test_the_graph_draws_on_the_context_windows_only():
    # A long A whose first frames are another motion (the arm held up): with the model's context
    # windows given, the graph holds A's last and B's first context seconds and nothing else,
    # so no frame of that earlier motion can be played into the transition.
    gap = _gap(59, a_frames=6 * PERIOD)
    gap.a_rotations = gap.a_rotations.copy()
    gap.a_rotations[:3 * PERIOD, 4] = exp(np.array([0.0, 0.0, 1.5]))
    whole = mg.build_graph(gap)
    gap.context_s = (2 * PERIOD / FPS, 2 * PERIOD / FPS)
    g = mg.build_graph(gap)
    assert (whole.clip_of == 0).sum() == 6 * PERIOD
    assert (g.clip_of == 0).sum() == 2 * PERIOD and (g.clip_of == 1).sum() == 2 * PERIOD
    up = exp(np.array([0.0, 0.0, 1.5]))
    assert not np.any(np.abs(g.rot[:, 4] - up).max(axis=(1, 2)) < 1e-9)   # the held-up arm is gone
    rots, _ = mg.fill(gap, hermite.fill)
    assert not np.any(np.abs(rots[:, 4] - up).max(axis=(1, 2)) < 0.2)


def test_joins_of_unmatched_phases_are_blended_not_popped():
    # A and B at phases no frame of the graph matches exactly: the joins carry an offset, which
    # the inertialization spreads, so no step is much larger than the motion's own.
    gap = _gap(59, a_frames=3 * PERIOD + 5, b_phase=7.5)
    rots, root = mg.fill(gap, hermite.fill)
    sk = gap.skeleton
    seq = global_transforms(sk, np.concatenate([gap.a_rotations[-1:], rots, gap.b_rotations[:1]]),
                            np.concatenate([gap.a_root[-1:], root, gap.b_root[:1]]))[1]
    cycle, _ = _periodic(PERIOD)
    own = global_transforms(sk, np.concatenate([cycle, cycle[:1]]), np.zeros((PERIOD + 1, 3)))[1]
    assert (np.linalg.norm(np.diff(seq, axis=0), axis=-1).max()
            <= 1.3 * np.linalg.norm(np.diff(own, axis=0), axis=-1).max())


def test_the_default_method_uses_the_graph_from_its_threshold_on(monkeypatch):
    calls = []
    monkeypatch.setattr(mg, "fill", lambda gap, short, library=None: calls.append(gap.n_frames))
    threshold_frames = int(np.ceil(mg.PARAMS.min_gap_s * FPS)) - 1    # (k + 1) / fps >= min_gap_s
    continuation.fill(_gap(threshold_frames - 1))
    assert calls == []
    continuation.fill(_gap(threshold_frames))
    assert calls == [threshold_frames]


def test_the_library_graph_is_built_once_and_cached(tmp_path):
    from lsopa_cli.graph_library import library_graph

    lib = tmp_path / "lib"
    lib.mkdir()
    for name in ("walk.bvh", "swing.bvh"):
        shutil.copy(SAMPLES / name, lib / name)
    skeleton = read_bvh(SAMPLES / "walk.bvh").skeleton
    cache = tmp_path / "cache"
    first, path, built = library_graph(lib, skeleton, cache=cache)
    assert built and path.is_file() and len(first.rotations) == 2
    again, path2, built2 = library_graph(lib, skeleton, cache=cache)
    assert not built2 and path2 == path
    for x, y in zip(first.features + first.rotations, again.features + again.rotations):
        np.testing.assert_array_equal(x, y)
    np.testing.assert_array_equal(first.jumps[0], again.jumps[0])
    # A damaged cache file is rebuilt, not used; a changed clip makes another cache file.
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))
    _, _, rebuilt = library_graph(lib, skeleton, cache=cache)
    assert rebuilt
    with open(lib / "swing.bvh", "a") as fh:
        fh.write("\n")
    _, path3, built3 = library_graph(lib, skeleton, cache=cache)
    assert built3 and path3 != path


def test_a_library_of_another_skeleton_is_a_clear_error(tmp_path):
    from lsopa_cli.errors import InputError
    from lsopa_cli.graph_library import library_graph

    (tmp_path / "lib").mkdir()
    shutil.copy(SAMPLES / "walk.bvh", tmp_path / "lib" / "walk.bvh")
    with pytest.raises(InputError, match="no clip of this skeleton"):
        library_graph(tmp_path / "lib", _skeleton(), cache=tmp_path / "cache")


def test_blend_refuses_a_missing_library_folder_before_any_work(tmp_path):
    from click.testing import CliRunner

    from lsopa_cli.cli import main

    out = tmp_path / "o.bvh"
    result = CliRunner().invoke(main, ["blend", str(SAMPLES / "walk.bvh"), str(SAMPLES / "swing.bvh"), "-o", str(out),
                                       "--frames", "60", "--library", str(tmp_path / "none")])
    assert result.exit_code == 2 and "not a folder of clips" in result.output
    assert not out.exists()


def test_a_bridge_out_of_a_turn_turns_on_as_its_ends_do():
    # A's last frame turns at 2 rad/s, the frame after the bridge not at all: the frame after is
    # placed turned by the ends' mean rate over the bridge (1 rad/s), so the short-gap curve
    # between them eases the turn out instead of turning on and back. Ends that do not turn
    # leave the heading as it was; the root lands ahead by the planar velocity either way.
    from types import SimpleNamespace

    from lsopa_cli.motion_ops import heading, yaw_matrix
    rot = np.repeat(np.eye(3)[None, None], 2, 0).repeat(2, 1)          # [2 nodes, 2 joints]
    vel = np.array([[0.0, 30.0, 2.0, 0.0], [0.0, 30.0, 0.0, 0.0]])     # A's last, v
    g = SimpleNamespace(vel=vel, rot=rot, root=np.zeros((2, 3)), unit_cm=1.0, a_last=0)
    prev = (np.repeat(yaw_matrix(0.3)[None], 2, 0), np.array([5.0, 90.0, 0.0]))
    steps, rate = 17, 30.0                                              # 0.6 s
    place = mg._after_bridge(g, prev, -1, 1, steps, rate)
    r, p = mg._placed(g.rot[1], g.root[1], place)
    assert heading(r[0]) == pytest.approx(0.3 + 1.0 * 0.6, abs=1e-9)
    assert np.linalg.norm(p[[0, 2]] - prev[1][[0, 2]]) == pytest.approx(30.0 * 0.6, rel=1e-9)
    g.vel = vel * np.array([1.0, 1.0, 0.0, 1.0])
    r, _ = mg._placed(g.rot[1], g.root[1], mg._after_bridge(g, prev, -1, 1, steps, rate))
    assert heading(r[0]) == pytest.approx(0.3, abs=1e-9)
