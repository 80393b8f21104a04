"""Files `lsopa evaluate` writes: metrics.json, per_frame.csv, figures; summary.md/.json of a suite."""

from __future__ import annotations

import csv
import io
import json
import statistics
from pathlib import Path

from ..fileio import atomic_write
from ..stages.ingest import read_clip
from .cases import Case
from .runner import evaluate_case


def _json(path: Path, obj) -> None:
    with atomic_write(path) as fh:
        json.dump(obj, fh, indent=1, sort_keys=True)
        fh.write("\n")


def write_case(result, out_dir, figures: bool = True) -> None:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    _json(out / "metrics.json", result.metrics)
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
                     "methods": {m: {"mean_er_cm": v["mean_er_cm"], "mean_er_rel_cm": v["mean_er_rel_cm"]}
                                 for m, v in result.metrics["methods"].items()}})
    if progress:
        progress(len(cases), len(cases), "done")
    summary = {"cases": rows, "methods": summarise(rows, methods)}
    _json(out / "summary.json", summary)
    with atomic_write(out / "summary.md") as fh:
        fh.write(summary_markdown(summary, methods))
    return summary


def summarise(rows: list[dict], methods) -> dict:
    out = {}
    for m in methods:
        ers = [r["methods"][m]["mean_er_cm"] for r in rows]
        wins = {o: sum(r["methods"][m]["mean_er_cm"] < r["methods"][o]["mean_er_cm"] for r in rows)
                for o in methods if o != m}
        out[m] = {"mean_er_cm": round(statistics.fmean(ers), 4), "median_er_cm": round(statistics.median(ers), 4),
                  "mean_er_rel_cm": round(statistics.fmean(r["methods"][m]["mean_er_rel_cm"] for r in rows), 4),
                  "wins": wins}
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
    lines += ["", f"Mean Er in cm over the transition frames ({len(summary['cases'])} cases; bold = best of the row).",
              "", "Wins (cases where the row method's mean Er is lower than the column method's):", "",
              "| method | " + " | ".join(methods) + " |", "|---|" + "---:|" * len(methods)]
    for m in methods:
        lines.append(f"| {m} | " + " | ".join("-" if o == m else str(s[m]["wins"][o]) for o in methods) + " |")
    return "\n".join(lines) + "\n"
