"""CI regression: every method on a fixed subset of real gaps, against the stored reference figures."""

import json

import pytest

from lsopa_cli.config import load_config
from lsopa_cli.evaluation.regression import (REFERENCE, SKATE_TOLERANCE_CM, TOLERANCE, TOLERANCE_CM,
                                             reference_figures, run_ci_suite)


# The case rerun to check reproducibility: one 15-frame gap every method fills (the whole
# suite once more would check the same thing four times over).
REPRO_CASE = "05_02-mid-15"


@pytest.fixture(scope="module")
def runs(cmu):
    """The whole subset, then the reproducibility case alone, in this one process."""
    return run_ci_suite(), run_ci_suite(only=[REPRO_CASE])


def _without_times(details):
    return {case: {m: {k: v for k, v in vals.items() if k != "wall_s"} for m, vals in d["methods"].items()}
            for case, d in details.items()}


def test_no_method_has_regressed_on_any_case(runs):
    reference = json.loads(REFERENCE.read_text())
    now = reference_figures(runs[0])
    assert set(now["cases"]) == set(reference["cases"])
    worse = []
    for case, figures in reference["cases"].items():
        assert set(now["cases"][case]) == set(figures), f"{case}: methods changed"
        for method, before in figures.items():
            after = now["cases"][case][method]
            if after > (1 + TOLERANCE) * before + TOLERANCE_CM:
                worse.append(f"{case} {method}: {after:.3f} cm (reference {before:.3f})")
    assert not worse, "mean Er rose over the tolerance (make update-reference if intended): " + "; ".join(worse)


def test_feet_of_the_default_method_have_not_regressed(runs):
    reference = json.loads(REFERENCE.read_text())
    default = reference["default_method"]
    now = reference_figures(runs[0])["foot_skate_cm"]
    worse = [f"{case} {now[case][default]:.3f} cm/frame (reference {figures[default]:.3f})"
             for case, figures in reference["foot_skate_cm"].items()
             if now[case][default] > (1 + TOLERANCE) * figures[default] + SKATE_TOLERANCE_CM]
    assert not worse, "foot skating rose over the tolerance: " + "; ".join(worse)
    for case, d in runs[0]["details"].items():
        assert d["methods"][default]["penetration_cm"] <= 1.0, case


def test_the_reference_covers_the_default_method(runs):
    reference = json.loads(REFERENCE.read_text())
    default = load_config(None)["solve"]["method"]
    assert reference["default_method"] == default
    assert all(default in figures for figures in reference["cases"].values())


def test_constraints_hold_at_every_lsopa_solution(runs):
    for case, d in runs[0]["details"].items():
        assert d["methods"]["lsopa"]["constraint_residual_max"] <= 1e-6, case


def test_runs_are_reproducible(runs):
    assert set(runs[1]["details"]) == {REPRO_CASE}
    again = _without_times(runs[1]["details"])[REPRO_CASE]
    assert set(again) == set(runs[0]["details"][REPRO_CASE]["methods"])    # every method, again
    assert _without_times(runs[0]["details"])[REPRO_CASE] == again
