"""CI regression: LSOPA on a fixed subset of real gaps, against the stored reference figures."""

import json

import pytest

from lsopa_cli.evaluation.regression import REFERENCE, TOLERANCE, reference_figures, run_ci_suite


@pytest.fixture(scope="module")
def runs(cmu):
    return run_ci_suite(), run_ci_suite()


def _without_times(details):
    return {case: {m: {k: v for k, v in vals.items() if k != "wall_s"} for m, vals in d["methods"].items()}
            for case, d in details.items()}


def test_lsopa_error_has_not_regressed(runs):
    reference = json.loads(REFERENCE.read_text())
    now = reference_figures(runs[0])
    assert now["methods"]["lsopa"] <= (1 + TOLERANCE) * reference["methods"]["lsopa"], (
        f"LSOPA mean Er {now['methods']['lsopa']:.3f} cm is over 10% above the reference "
        f"{reference['methods']['lsopa']:.3f} (make update-reference if this is intended)")
    assert set(now["cases"]) == set(reference["cases"])


def test_constraints_hold_at_every_lsopa_solution(runs):
    for case, d in runs[0]["details"].items():
        assert d["methods"]["lsopa"]["constraint_residual_max"] <= 1e-6, case


def test_runs_are_reproducible(runs):
    assert _without_times(runs[0]["details"]) == _without_times(runs[1]["details"])
