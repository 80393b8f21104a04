"""The CI regression run: a small fixed subset of the suite against stored reference figures.

`python -m lsopa_cli.evaluation.regression --update` (`make update-reference`) rewrites
tests/reference/ci_suite.json and prints what changed; tests/evaluation/test_regression.py fails
when any method's mean Er on any case of the subset rises more than TOLERANCE above its stored
figure, when the default method's foot skating does, or when the default method is not the one
the reference was made with.
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

from ..config import load_config
from .cases import load_suite
from .report import run_suite

REPO = Path(__file__).resolve().parents[2]
SUITE = REPO / "configs" / "suites" / "ci.yaml"
REFERENCE = REPO / "tests" / "reference" / "ci_suite.json"
TOLERANCE = 0.10      # a method's mean Er on a case may rise at most 10% above the reference
TOLERANCE_CM = 0.05   # ... plus this much, so near-zero errors do not fail on rounding
SKATE_TOLERANCE_CM = 0.02   # foot skating (cm/frame) may rise 10% plus this much


def run_ci_suite(only: list[str] | None = None) -> dict:
    """The CI subset with the default config: {"summary": ..., "details": {case: metrics}}; `only`
    names the cases to run (default every one)."""
    config = load_config(None)
    suite = load_suite(str(SUITE), float(config["init"]["model_fps"]))
    if only is not None:
        unknown = set(only) - {c.name for c in suite["cases"]}
        if unknown:
            raise KeyError(f"no such CI case: {', '.join(sorted(unknown))}")
        suite = {**suite, "cases": [c for c in suite["cases"] if c.name in only]}
    with tempfile.TemporaryDirectory() as tmp:
        summary = run_suite(suite, config, tmp)
        details = {c.name: json.loads((Path(tmp) / "cases" / c.name / "metrics.json").read_text())
                   for c in suite["cases"]}
    return {"summary": summary, "details": details}


def reference_figures(run: dict) -> dict:
    s = run["summary"]
    return {"default_method": load_config(None)["solve"]["method"],
            "methods": {m: v["mean_er_cm"] for m, v in s["methods"].items()},
            "cases": {c["name"]: {m: v["mean_er_cm"] for m, v in c["methods"].items()} for c in s["cases"]},
            "foot_skate_cm": {c["name"]: {m: v["foot_skate_cm"] for m, v in c["methods"].items()}
                              for c in s["cases"]}}


def main(argv: list[str]) -> int:
    if "--update" not in argv:
        print("usage: python -m lsopa_cli.evaluation.regression --update", file=sys.stderr)
        return 2
    new = reference_figures(run_ci_suite())
    old = json.loads(REFERENCE.read_text()) if REFERENCE.exists() else None
    REFERENCE.parent.mkdir(parents=True, exist_ok=True)
    REFERENCE.write_text(json.dumps(new, indent=1, sort_keys=True) + "\n")
    print(f"wrote {REFERENCE.relative_to(REPO)}")
    for m, v in new["methods"].items():
        before = old["methods"].get(m) if old else None
        change = "" if before is None else f"  (was {before:.3f}, {100 * (v - before) / before:+.1f}%)"
        print(f"  {m:8s} mean Er {v:.3f} cm{change}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
