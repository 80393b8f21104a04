"""The matching cost, the exit/entry search (--search) and the automatic length (--frames auto)."""

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from lsopa_cli.artifacts import read_artifact
from lsopa_cli.cli import main
from lsopa_cli.formats.bvh import read_bvh
from lsopa_cli.motion_ops import yaw_matrix
from lsopa_cli.skeleton import Motion, global_transforms
from lsopa_cli.stage_data.clip import slice_motion
from lsopa_cli.transition.length import LENGTH, auto_seconds
from lsopa_cli.transition.matching import MatchParams, match_cost
from lsopa_cli.transition.search import SearchParams, find_cuts

SAMPLES = Path(__file__).resolve().parents[2] / "data_samples"
WALK, SWING = SAMPLES / "walk.bvh", SAMPLES / "swing.bvh"


def positions_cm(motion):
    return global_transforms(motion.skeleton, motion.rotations, motion.root_positions)[1] * motion.skeleton.unit_cm


def test_match_cost_ignores_where_b_stands_and_where_it_faces():
    """A clip against a copy of itself turned 130 degrees about the vertical and moved 3 m: every
    frame matches its own copy exactly and others worse."""
    walk = read_bvh(WALK)
    p = positions_cm(walk)[:80]
    moved = p @ yaw_matrix(np.radians(130.0)).T + [300.0, 0.0, -120.0]
    cost = match_cost(p, moved, walk.fps)
    np.testing.assert_allclose(np.diag(cost), 0.0, atol=1e-4)    # cm; sqrt of rounding
    off = cost + np.diag(np.full(len(p), np.inf))
    assert (off.min(axis=1) > 0.05).all()
    # The velocity and contact terms count: a pose moving the other way (time reversed) costs more.
    backward = match_cost(p, moved[::-1], walk.fps, params=MatchParams(velocity_s=1 / 30))
    still = match_cost(p, moved[::-1], walk.fps, params=MatchParams(velocity_s=0.0))
    assert (backward[np.arange(80), 79 - np.arange(80)] > still[np.arange(80), 79 - np.arange(80)] + 0.1).all()
    feet_a, feet_b = np.ones((80, 2), bool), np.zeros((80, 2), bool)
    with_feet = match_cost(p, moved, walk.fps, feet_a, feet_b, MatchParams(contact_cm=15.0))
    np.testing.assert_allclose(with_feet - cost, 15.0, atol=1e-9)


@pytest.mark.parametrize("cut_at", [1000, 2000])
def test_search_finds_the_cut_in_one_take(cut_at, cmu):
    """13_29 (standing exercises) cut into A = frames ..c-1 and B = c+15.. (a 16-step gap): with
    no price on dropped frames, the best-matching exit and entry for that gap are the frames
    either side of the cut (within 0.05 s), out of 1 s of each."""
    from lsopa_cli.formats.asfamc import load_asfamc
    take = load_asfamc(cmu / "13" / "13_29.amc")
    take = slice_motion(take, cut_at - 300, cut_at + 300)       # 2.5 s either side is plenty
    g, cut_at = 15, 300
    a, b = slice_motion(take, 0, cut_at), slice_motion(take, cut_at + g, take.n_frames)
    cut = find_cuts(a, b, 1.0, (g + 1) / take.fps, SearchParams(drop_cm_per_s=0.0))[0]
    tol = int(0.05 * take.fps)
    assert abs(cut.exit_frame - (cut_at - 1)) <= tol and cut.entry_frame <= tol, cut
    # ... and a pair a second away from the cut matches worse than the cut.
    far = find_cuts(slice_motion(a, 0, cut_at - 120), b, 0.01, (g + 1) / take.fps,
                    SearchParams(drop_cm_per_s=0.0))[0]
    assert far.cost > cut.cost


def test_auto_length_from_the_pose_distance_and_the_root_s_speed():
    walk = read_bvh(WALK)
    # The same still pose at both ends: nothing to cover, the shortest length.
    still = Motion(walk.skeleton, np.repeat(walk.rotations[:1], 30, 0), np.repeat(walk.root_positions[:1], 30, 0), walk.fps)
    seconds, parts = auto_seconds(still, still)
    assert seconds == LENGTH.min_s and parts["pose_s"] < 1e-6 and parts["speed_s"] < 1e-6
    # A walk into a stand in its last pose: the root must stop; that takes speed / accel.
    stand = Motion(walk.skeleton, np.repeat(walk.rotations[-1:], 30, 0), np.repeat(walk.root_positions[-1:], 30, 0), walk.fps)
    seconds, parts = auto_seconds(walk, stand)
    w = int(round(0.1 * walk.fps))
    step = (walk.root_positions[-1] - walk.root_positions[-1 - w]) / w * walk.fps * walk.skeleton.unit_cm
    speed = np.hypot(step[0], step[2])
    assert parts["speed_s"] == pytest.approx(speed / LENGTH.accel_cm_s2, rel=1e-6)
    # (the pose is the same, but the held frame's ground, the level its feet stand at, is not the
    # walk's, which moves its heights a little)
    assert parts["pose_s"] < 0.5 * parts["speed_s"]
    assert seconds == pytest.approx(min(max(speed / LENGTH.accel_cm_s2, LENGTH.min_s), LENGTH.max_s))
    # A walk into the walk's first frame: the pose changes, at the walk's own joint speed.
    seconds2, parts2 = auto_seconds(walk, slice_motion(walk, 0, 30))
    assert parts2["pose_s"] > 0.1 and LENGTH.min_s <= seconds2 <= LENGTH.max_s


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def test_blend_with_search_keeps_a_to_its_exit_and_b_from_its_entry(tmp_path):
    """Also the transition table: the blend's artifacts where `make batch` puts them give a row
    naming the exit and entry frames and the cost the transition artifact holds."""
    from lsopa_cli.batch import clip_keys
    from lsopa_cli.library import COLUMNS, pair_row

    keys = clip_keys([str(WALK), str(SWING)])
    name = f"{keys[str(WALK)]}--{keys[str(SWING)]}"
    art, out_dir = tmp_path / "build" / "pairs" / name, tmp_path / "out"
    out_dir.mkdir()
    result = run("blend", WALK, SWING, "-o", out_dir / f"{name}.bvh", "--search", "0.5", "--frames", "15",
                 "--keep-artifacts", art, "--method", "inertialization")
    assert result.exit_code == 0, result.output
    trans = read_artifact(art / "transition.h5", "solve", "t")["transition"]
    exit_frame, entry_frame, k = int(trans["exit_frame"]), int(trans["entry_frame"]), len(trans["rotations"])
    out, a, b = read_bvh(out_dir / f"{name}.bvh"), read_bvh(WALK), read_bvh(SWING)
    assert a.n_frames - 1 - exit_frame <= 0.5 * a.fps + 1 and entry_frame <= 0.5 * a.fps + 1
    assert exit_frame < a.n_frames - 1, "this pair's best-matching cut is kept (its transition is no worse)"
    assert f"A's exit at frame {exit_frame}, B's entry at frame {entry_frame}" in result.output
    assert f"{trans['match_cost']:.1f} cm" in result.output
    assert out.n_frames == exit_frame + 1 + k + b.n_frames - entry_frame
    np.testing.assert_allclose(out.channel_values[: exit_frame + 1], a.channel_values[: exit_frame + 1], atol=1e-6)
    # B from its entry: the same local rotations (a rigid copy).
    np.testing.assert_allclose(out.rotations[exit_frame + 1 + k:, 1:], b.rotations[entry_frame:, 1:], atol=1e-5)
    row = pair_row(str(WALK), str(SWING), tmp_path / "build", out_dir, keys)
    assert {"exit_frame", "entry_frame", "match_cost"} <= set(COLUMNS)
    assert (row["exit_frame"], row["entry_frame"]) == (exit_frame, entry_frame)
    assert row["match_cost"] == pytest.approx(float(trans["match_cost"]), abs=1e-3)
    assert row["frames"] == 15


def test_blend_with_search_and_auto_frames_reports_the_length(tmp_path):
    result = run("blend", WALK, SWING, "-o", tmp_path / "out.bvh", "--search", "0.5", "--frames", "auto",
                 "--keep-artifacts", tmp_path / "art", "--method", "inertialization")
    assert result.exit_code == 0, result.output
    trans = read_artifact(tmp_path / "art" / "transition.h5", "solve", "t")["transition"]
    assert LENGTH.min_s <= float(trans["length_s"]) <= LENGTH.max_s and "frames auto:" in result.output
    assert "solve: search (0.5 s): " in result.output


@pytest.mark.parametrize("args, expected", [
    (["--search", "--method", "lsopa"], "solve.search needs a pose method"),
    (["--frames", "soon"], "not an integer or auto"),
    (["--search", "0"], "solve.search' must be > 0"),
])
def test_bad_search_and_frames_options_are_one_line_errors(args, expected, tmp_path):
    result = run("blend", WALK, SWING, "-o", tmp_path / "out.bvh", *args)
    assert result.exit_code == 2 and expected in result.output, result.output
    assert "Traceback" not in result.output and not (tmp_path / "out.bvh").exists()



def test_search_keeps_the_ends_of_a_gap_the_motion_graph_fills(tmp_path):
    """A 4 s continuation gap is made of the clips' own frames, joined where they look alike from
    A's last frame into B's first: the graph picks its own joins, so the search keeps both ends
    (and says so); a 0.5 s gap of the same clips is searched."""
    long_art, short_art = tmp_path / "long", tmp_path / "short"
    result = run("blend", WALK, SWING, "-o", tmp_path / "long.bvh", "--search", "--frames", "120",
                 "--keep-artifacts", long_art)
    assert result.exit_code == 0, result.output
    trans = read_artifact(long_art / "transition.h5", "solve", "t")["transition"]
    a = read_bvh(WALK)
    assert (int(trans["exit_frame"]), int(trans["entry_frame"])) == (a.n_frames - 1, 0)
    assert float(trans["match_cost"]) == float(trans["end_cost"])
    assert "kept A's last frame" in result.output
    result = run("blend", WALK, SWING, "-o", tmp_path / "short.bvh", "--search", "--frames", "15",
                 "--keep-artifacts", short_art)
    assert result.exit_code == 0, result.output
    trans = read_artifact(short_art / "transition.h5", "solve", "t")["transition"]
    assert float(trans["match_cost"]) < float(trans["end_cost"])


def test_candidate_cuts_are_distinct_best_first_and_end_with_the_clips_ends():
    walk, swing = read_bvh(WALK), read_bvh(SWING)
    params = SearchParams()
    cuts = find_cuts(walk, swing, 1.0, 0.5, params)
    *moved, ends = cuts
    assert (ends.exit_frame, ends.entry_frame) == (walk.n_frames - 1, 0) and ends.cost == ends.end_cost
    assert 1 <= len(moved) <= params.candidates
    near = round(params.distinct_s * walk.fps)
    priced = [c.cost + params.drop_cm_per_s * (walk.n_frames - 1 - c.exit_frame + c.entry_frame) / walk.fps
              for c in moved]
    assert max(priced) < ends.cost and priced == sorted(priced)      # better than the ends, best first
    for k, c in enumerate(moved):
        for d in moved[:k]:
            assert abs(c.exit_frame - d.exit_frame) >= near or abs(c.entry_frame - d.entry_frame) >= near


def test_the_first_candidate_no_worse_than_the_ends_is_kept():
    """choose_cut on made-up figures: a candidate worse on one animator measure, or failing a
    limit the ends meet, is declined; one no worse on every measure is kept; none: the ends."""
    from lsopa_cli.transition.cut_choice import JUDGED, choose_cut

    ends = {k: 1.0 for k in JUDGED}
    met = {"seam_acc": True, "speed": False}
    figures = {
        "seam_worse": ({**ends, "seam_acc_ratio": 1.01}, met),
        "legs_closer": ({**ends, "legs_ratio": 0.9, "novelty_ratio": 0.5}, met),
        "fails_a_limit": ({**ends, "novelty_ratio": 0.5}, {"seam_acc": False, "speed": True}),
        "better": ({**ends, "novelty_ratio": 0.8, "legs_ratio": 1.2}, {"seam_acc": True, "speed": False}),
        "ends": (ends, met),
    }
    judge = lambda name: figures[name]                                     # noqa: E731
    make = lambda name: name                                               # noqa: E731
    assert choose_cut(["seam_worse", "legs_closer", "fails_a_limit", "better", "ends"], make, judge) == ("better", 3)
    assert choose_cut(["seam_worse", "fails_a_limit", "ends"], make, judge) == ("ends", 2)
    assert choose_cut(["ends"], make, judge) == ("ends", 0)


@pytest.mark.parametrize("frames", ["15", "auto"])
def test_a_searched_blend_is_no_worse_than_the_blend_at_the_ends(frames, tmp_path):
    """Measured from the written files as `lsopa evaluate` measures them: with --search every
    animator measure is no worse than without it and every limit met without it is met. (At 15
    frames this pair's best-matching cut is kept; with auto, whose length follows the cut, every
    candidate's transition is worse on some measure and the ends are kept.)"""
    import re

    from lsopa_cli.evaluation.pairs import checks, measure_bvh
    from lsopa_cli.transition.cut_choice import JUDGED

    figures = []
    for extra in ([], ["--search", "0.5"]):
        out = tmp_path / f"out{len(extra)}.bvh"
        result = run("blend", WALK, SWING, "-o", out, "--frames", frames, *extra)
        assert result.exit_code == 0, result.output
        t0, t1 = map(int, re.search(r"transition frames (\d+):(\d+)", result.output).groups())
        f = measure_bvh(out, t0, t1, 2.0)
        figures.append((f, checks(f, 15)))
    (ends, met), (searched, met_searched) = figures
    for k, better in JUDGED.items():
        assert (searched[k] - ends[k]) * better >= 0.0, k
    assert all(met_searched[k] for k, ok in met.items() if ok)
