"""Evaluation parts: the model-free baselines, the error figures, gap parsing, the CLI outputs."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from scipy.spatial.transform import Rotation

from lsopa_cli.cli import main
from lsopa_cli.errors import InputError
from lsopa_cli.evaluation import metrics
from lsopa_cli.transition.methods.hermite import hermite
from lsopa_cli.transition.methods.slerp import slerp
from lsopa_cli.evaluation.cases import parse_gap, parse_methods
from lsopa_cli.evaluation.report import summarise

SAMPLES = Path(__file__).resolve().parents[2] / "data_samples"


def _spinning(n, omega, axis=(0.3, 1.0, 0.2), joints=3):
    """Joints turning at a constant angular velocity (rad per frame), root moving at constant speed."""
    axis = np.asarray(axis) / np.linalg.norm(axis)
    t = np.arange(n)
    rots = np.stack([Rotation.from_rotvec(np.outer(omega * t * (j + 1), axis)).as_matrix() for j in range(joints)], axis=1)
    roots = np.outer(t, [0.5, 0.0, 1.5]) + [0, 90, 0]
    return rots, roots


def test_hermite_and_slerp_are_exact_on_constant_velocity():
    rots, roots = _spinning(20, 0.05)
    k = 10                                    # frames 5..14 cut; A ends at 4, B starts at 15
    for fill in (hermite(rots[3:5], roots[3:5], rots[15:17], roots[15:17], k),
                 slerp(rots[4], roots[4], rots[15], roots[15], k)):
        np.testing.assert_allclose(fill[0], rots[5:15], atol=1e-9)
        np.testing.assert_allclose(fill[1], roots[5:15], atol=1e-9)


def test_hermite_keeps_the_end_velocities_where_slerp_stops():
    """A joint that moves at A's end and stands still at B's start: Hermite leaves A at A's
    speed, SLERP at the mean speed over the gap."""
    omega = 0.08
    a = Rotation.from_rotvec(np.outer([0, 1, 2], [0, 0, omega])).as_matrix()[:, None]   # [3, 1, 3, 3]
    b = np.repeat(Rotation.from_rotvec([0, 0, omega * 6]).as_matrix()[None, None], 2, axis=0)
    roots = np.zeros((2, 3))
    k = 7
    h, _ = hermite(a[-2:], roots, b, roots, k)
    s, _ = slerp(a[-1], roots[0], b[0], roots[0], k)
    first_step = lambda r: Rotation.from_matrix(a[-1, 0].T @ r[0, 0]).magnitude()   # noqa: E731
    assert abs(first_step(h) - omega) < 0.2 * omega
    assert abs(first_step(s) - omega * 4 / 8) < 1e-9          # (6 - 2) omega spread over 8 steps


def test_error_figures():
    rng = np.random.default_rng(0)
    truth = rng.normal(size=(5, 4, 3)) * 10
    shifted = truth + [3.0, 0.0, 4.0]
    np.testing.assert_allclose(metrics.er_per_frame(truth, shifted), 5.0)
    np.testing.assert_allclose(metrics.er_root_relative(truth, shifted), 0.0, atol=1e-12)
    rots = Rotation.random(20, random_state=1).as_matrix().reshape(5, 4, 3, 3)
    turned = rots @ Rotation.from_rotvec([0, 0, np.radians(10)]).as_matrix()
    np.testing.assert_allclose(metrics.rotation_error_deg(rots, turned), 10.0)
    # A foot on the ground sliding 2 cm a frame, then lifted: only the contact frames count.
    foot = np.zeros((6, 1, 3))
    foot[:, 0, 0] = np.arange(6) * 2.0
    foot[4:, 0, 1] = 20.0
    assert metrics.foot_skating(foot, ground=0.0) == pytest.approx(2.0)
    # a point that stands 5 cm up when planted (an ankle) is in contact 5 cm up
    assert metrics.foot_skating(foot + [0, 5, 0], ground=0.0) == 0.0
    assert metrics.foot_skating(foot + [0, 5, 0], ground=0.0, clearance=5.0) == pytest.approx(2.0)
    line = np.linspace(0, 1, 10)[:, None, None] * np.ones((1, 2, 3))
    bumpy = line.copy()
    bumpy[5] += 0.5
    assert metrics.smoothness_ratio(line + 1e-3 * np.arange(10)[:, None, None] ** 2, bumpy) > 10


def test_gap_and_methods_parsing():
    assert parse_gap("300:15", 30) == (300, 15)
    assert parse_gap("10s:0.5s", 30) == (300, 15)
    for bad in ("300", "a:15", "0:15", "10:0"):
        with pytest.raises(InputError):
            parse_gap(bad, 30)
    assert parse_methods("lsopa,hermite") == ("lsopa", "hermite")
    with pytest.raises(InputError, match="magic"):
        parse_methods("lsopa,magic")


def test_win_counts():
    rows = [{"methods": {"a": {"mean_er_cm": 1.0, "mean_er_rel_cm": 1.0}, "b": {"mean_er_cm": 2.0, "mean_er_rel_cm": 2.0}}},
            {"methods": {"a": {"mean_er_cm": 3.0, "mean_er_rel_cm": 1.0}, "b": {"mean_er_cm": 2.0, "mean_er_rel_cm": 2.0}}},
            {"methods": {"a": {"mean_er_cm": 0.5, "mean_er_rel_cm": 1.0}, "b": {"mean_er_cm": 2.0, "mean_er_rel_cm": 2.0}}}]
    s = summarise(rows, ("a", "b"))
    assert s["a"]["wins"] == {"b": 2} and s["b"]["wins"] == {"a": 1}
    assert s["a"]["median_er_cm"] == 1.0


def test_evaluate_command_on_the_sample_walk(tmp_path):
    """The walk sample is one continuous take: cut half a second out of it and fill it."""
    out = tmp_path / "ev"
    result = CliRunner().invoke(main, ["evaluate", str(SAMPLES / "walk.bvh"), "--gap", "60:15",
                                       "--context", "1.5", "-o", str(out)])
    assert result.exit_code == 0, result.output
    m = json.loads((out / "metrics.json").read_text())
    assert set(m["methods"]) == {"lsopa", "linear", "random", "slerp", "hermite", "continuation", "inertialization",
                                 "dead_blending"}
    assert m["case"]["transition_frames"] == 63 and m["case"]["context_a"] == 45
    for v in m["methods"].values():
        assert len(v["er_cm"]) == 63
        assert v["mean_er_cm"] == pytest.approx(np.mean(v["er_cm"]), abs=1e-5)
    assert m["methods"]["lsopa"]["constraint_residual_max"] <= 1e-6
    # A periodic walk is what velocity-matched interpolation is made for.
    assert m["methods"]["hermite"]["mean_er_cm"] < m["methods"]["slerp"]["mean_er_cm"]
    rows = list(csv.reader((out / "per_frame.csv").open()))
    assert len(rows) == 64 and rows[0][0] == "frame"
    for fig in ("error.png", "latent.png", "filmstrip.png"):
        assert (out / fig).stat().st_size > 10_000


def test_evaluate_bad_gap_is_one_line(tmp_path):
    result = CliRunner().invoke(main, ["evaluate", str(SAMPLES / "walk.bvh"), "--gap", "200:15", "-o", str(tmp_path / "e")])
    assert result.exit_code == 2 and "beyond" in result.output
