"""The no-truth pairs suite: loading, the limits, and a run on the samples that measures what
`lsopa blend` writes."""

import json
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from lsopa_cli.cli import main
from lsopa_cli.errors import InputError
from lsopa_cli.evaluation.pairs import LIMITS, checks, load_pairs, measure_bvh, within_limits

ROOT = Path(__file__).resolve().parents[2]


def _suite(tmp_path, text):
    path = tmp_path / "pairs.yaml"
    path.write_text(f"data_root: {ROOT / 'data_samples'}\n" + text)
    return path


def test_load_pairs_defaults_and_errors(tmp_path):
    spec = load_pairs(str(_suite(tmp_path, "pairs:\n  - {name: p, a: walk.bvh, b: swing.bvh}\n"
                                           "  - {name: q, a: walk.bvh, b: swing.bvh, frames: [7], fps_b: 60}\n")))
    p, q = spec["pairs"]
    assert p.frames == (15, 30, 60, 120) and q.frames == (7,) and q.fps_b == 60
    assert p.a == str(ROOT / "data_samples" / "walk.bvh") and spec["window"] == 2.0
    for bad, why in (("pairs: []\n", "non-empty"),
                     ("pairs:\n  - {name: p, a: walk.bvh}\n", "needs name, a and b"),
                     ("pairs:\n  - {name: p, a: walk.bvh, b: swing.bvh, frames: [0]}\n", "whole numbers"),
                     ("pairs:\n  - {name: p, a: walk.bvh, b: swing.bvh, speed: 2}\n", "unknown key 'speed'"),
                     ("methods: [magic]\npairs:\n  - {name: p, a: walk.bvh, b: swing.bvh}\n", "magic"),
                     ("pairs:\n  - {name: p, a: walk.bvh, b: swing.bvh}\n  - {name: p, a: walk.bvh, b: swing.bvh}\n",
                      "unique")):
        with pytest.raises(InputError, match=why):
            load_pairs(str(_suite(tmp_path, bad)))


def _figures(**kw):
    base = {"skate_cm": 0.1, "clips_skate_cm": 0.1, "penetration_pct": 0.0, "speed_ratio": 1.0,
            "foot_level_pct": 0.0, "root_speed_ratio": 1.0, "turning_deg": 10.0, "required_turning_deg": 0.0,
            "novelty_ratio": 0.8, "legs_ratio": 0.9, "root_dip_pct": 0.0, "seam_acc_ratio": 1.0,
            "still_s": 0.0, "clips_still_s": 0.0}
    return {**base, **kw}


def test_checks_apply_the_limits():
    assert all(checks(_figures(), 15).values()) and set(checks(_figures(), 15)) == {
        "skate", "penetration", "speed", "novelty", "legs", "root_dip", "seam_acc"}
    assert set(checks(_figures(), 60)) == set(LIMITS)
    assert not checks(_figures(skate_cm=0.16), 15)["skate"]
    assert checks(_figures(skate_cm=0.07, clips_skate_cm=0.0), 15)["skate"]      # under the floor
    assert not checks(_figures(penetration_pct=1.1), 15)["penetration"]
    assert not checks(_figures(speed_ratio=1.3), 15)["speed"]
    assert not checks(_figures(turning_deg=120), 60)["turning"]
    assert checks(_figures(turning_deg=150, required_turning_deg=150), 60)["turning"]   # the clips need it
    assert not checks(_figures(foot_level_pct=2.0), 120)["foot_level"]
    assert not checks(_figures(root_speed_ratio=2.0), 120)["root_speed"]
    assert not checks(_figures(novelty_ratio=1.15), 15)["novelty"] and checks(_figures(novelty_ratio=1.05), 15)["novelty"]
    assert not checks(_figures(legs_ratio=0.25), 15)["legs"] and checks(_figures(legs_ratio=0.35), 15)["legs"]
    assert not checks(_figures(root_dip_pct=3.5), 30)["root_dip"] and checks(_figures(root_dip_pct=2.5), 30)["root_dip"]
    assert not checks(_figures(seam_acc_ratio=1.3), 15)["seam_acc"]
    # stillness: from N' 60 on, half a second beyond the clips' own still run
    assert "still" not in checks(_figures(still_s=3.0), 30)
    assert not checks(_figures(still_s=1.6, clips_still_s=1.0), 60)["still"]
    assert checks(_figures(still_s=1.4, clips_still_s=1.0), 60)["still"]
    # ... counted apart: a still-only failure is still within every limit
    assert within_limits(checks(_figures(still_s=3.0), 60))
    assert not within_limits(checks(_figures(legs_ratio=0.1), 60))


def test_pairs_suite_measures_what_blend_writes(tmp_path):
    suite = _suite(tmp_path, "methods: [continuation]\nframes: [15, 60]\n"
                             "pairs:\n  - {name: walk-swing, a: walk.bvh, b: swing.bvh}\n")
    out = tmp_path / "ev"
    result = CliRunner().invoke(main, ["evaluate", "--suite", str(suite), "-o", str(out)])
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert [r["name"] for r in summary["cases"]] == ["walk-swing-15", "walk-swing-60"]
    assert summary["methods"]["continuation"]["cases"] == 2
    assert (out / "summary.md").read_text().count("| walk-swing-") == 2
    # The same pair through `lsopa blend`, measured from its file, gives the suite's figures.
    bvh = tmp_path / "b.bvh"
    blended = CliRunner().invoke(main, ["blend", str(ROOT / "data_samples/walk.bvh"),
                                        str(ROOT / "data_samples/swing.bvh"), "-o", str(bvh), "--frames", "60"])
    assert blended.exit_code == 0, blended.output
    t0, t1 = map(int, re.search(r"transition frames (\d+):(\d+)", blended.output).groups())
    figures = measure_bvh(bvh, t0, t1, 2.0)
    row = summary["cases"][1]["methods"]["continuation"]
    for key, value in figures.items():
        assert row[key] == pytest.approx(value, abs=1e-4), key
    assert set(row["checks"]) == set(LIMITS)
