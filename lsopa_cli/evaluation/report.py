"""Files `lsopa evaluate` writes: metrics.json, per_frame.csv, figures; summary.md/.json of a suite."""

from __future__ import annotations

import csv
import io
import statistics
from pathlib import Path

from ..fileio import atomic_write, write_json
from ..stages.ingest import read_clip
from .cases import Case
from .runner import evaluate_case


def write_case(result, out_dir, figures: bool = True) -> None:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "metrics.json", result.metrics)
    methods = list(result.metrics["methods"])
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["frame"] + [f"er_cm_{m}" for m in methods])
    n = len(next(iter(result.metrics["methods"].values()))["er_cm"])
    for f in range(n):
        writer.writerow([f + 1] + [f"{result.metrics['methods'][m]['er_cm'][f]:.6f}" for m in methods])
    with atomic_write(out / "per_frame.csv") as fh:
        fh.write(buf.getvalue())
    if figures:
        from .figures import case_figures
        case_figures(result, out)


def run_suite(suite: dict, config: dict, out_dir, progress=None) -> dict:
    """Evaluate every case; write cases/<name>/{metrics.json, per_frame.csv}, summary.json and
    summary.md; return the summary. progress(i, n, case_name) is called before each case."""
    out = Path(out_dir)
    cases: list[Case] = suite["cases"]
    methods = suite["methods"]
    rows = []
    takes = {}
    for i, case in enumerate(cases):
        if progress:
            progress(i, len(cases), case.name)
        key = (case.take, case.asf, case.fps)
        if key not in takes:
            takes = {key: read_clip(case.take, case.asf, case.fps)[0]}   # keep one take in memory
        result = evaluate_case(case, config, methods, suite.get("context"), take=takes[key])
        write_case(result, out / "cases" / case.name, figures=False)
        rows.append({"name": case.name, "take": Path(case.take).name, "gap_start": case.gap_start,
                     "gap_length": case.gap_length,
                     "methods": {m: {k: v[k] for k in CASE_FIGURES} for m, v in result.metrics["methods"].items()},
                     "truth": result.metrics["truth"]})
    if progress:
        progress(len(cases), len(cases), "done")
    summary = {"cases": rows, "methods": summarise(rows, methods),
               "truth": {"foot_skate_cm": _mean(r["truth"]["foot_skate_cm"] for r in rows),
                         "penetration_cm": max(r["truth"]["penetration_cm"] for r in rows)}}
    write_json(out / "summary.json", summary)
    with atomic_write(out / "summary.md") as fh:
        fh.write(summary_markdown(summary, methods))
    return summary


# What a suite's summary keeps of each case's figures (metrics.json has them all).
CASE_FIGURES = ("mean_er_cm", "mean_er_rel_cm", "mean_er_unfinished_cm", "foot_skate_cm", "penetration_cm",
                "speed_ratio", "npss")


def _mean(values) -> float:
    return round(statistics.fmean(values), 4)


def summarise(rows: list[dict], methods) -> dict:
    """Per method over the cases: mean and median Er, the means of the root-relative and
    unfinished Er, of foot skating and NPSS, the worst (largest) penetration and joint speed
    ratio, and the wins against every other method."""
    out = {}
    for m in methods:
        figs = [r["methods"][m] for r in rows]
        ers = [f["mean_er_cm"] for f in figs]
        wins = {o: sum(r["methods"][m]["mean_er_cm"] < r["methods"][o]["mean_er_cm"] for r in rows)
                for o in methods if o != m}
        out[m] = {"mean_er_cm": _mean(ers), "median_er_cm": round(statistics.median(ers), 4), "wins": wins,
                  **{k: _mean(f[k] for f in figs)
                     for k in ("mean_er_rel_cm", "mean_er_unfinished_cm", "foot_skate_cm", "npss") if k in figs[0]},
                  **{k: round(max(f[k] for f in figs), 4) for k in ("penetration_cm", "speed_ratio") if k in figs[0]}}
    return out


def summary_markdown(summary: dict, methods) -> str:
    lines = ["| case | gap (start:length, model frames) | " + " | ".join(methods) + " |",
             "|---|---|" + "---:|" * len(methods)]
    for r in summary["cases"]:
        best = min(methods, key=lambda m: r["methods"][m]["mean_er_cm"])
        cells = [(f"**{r['methods'][m]['mean_er_cm']:.2f}**" if m == best else f"{r['methods'][m]['mean_er_cm']:.2f}")
                 for m in methods]
        lines.append(f"| {r['name']} | {r['gap_start']}:{r['gap_length']} | " + " | ".join(cells) + " |")
    s = summary["methods"]
    lines.append("| **mean** | | " + " | ".join(f"{s[m]['mean_er_cm']:.2f}" for m in methods) + " |")
    lines.append("| **median** | | " + " | ".join(f"{s[m]['median_er_cm']:.2f}" for m in methods) + " |")
    if "foot_skate_cm" in s[methods[0]]:
        t = summary["truth"]
        lines += ["", "| figure | truth | " + " | ".join(methods) + " |", "|---|---:|" + "---:|" * len(methods)]
        for key, label, truth in (("mean_er_unfinished_cm", "mean Er without the feet finished, cm", None),
                                  ("foot_skate_cm", "foot skating in contact, cm/frame (mean)", t["foot_skate_cm"]),
                                  ("penetration_cm", "deepest under the ground, cm (worst case)", t["penetration_cm"]),
                                  ("speed_ratio", "largest joint speed / truth's (worst case)", 1.0),
                                  ("npss", "NPSS (mean; 0 = the truth's spectrum)", 0.0)):
            lines.append(f"| {label} | {'' if truth is None else f'{truth:.3f}'} | "
                         + " | ".join(f"{s[m][key]:.3f}" for m in methods) + " |")
    lines += ["", f"Mean Er in cm over the transition frames ({len(summary['cases'])} cases; bold = best of the row).",
              "", "Wins (cases where the row method's mean Er is lower than the column method's):", "",
              "| method | " + " | ".join(methods) + " |", "|---|" + "---:|" * len(methods)]
    for m in methods:
        lines.append(f"| {m} | " + " | ".join("-" if o == m else str(s[m]["wins"][o]) for o in methods) + " |")
    return "\n".join(lines) + "\n"
