"""The no-truth suite: blends of unrelated clips, judged against the clips' own motion.

A pairs suite (``configs/suites/pairs.yaml``) lists pairs of takes and the transition lengths N'
to blend them at. Each pair runs through the runner's chain (pipeline.Chain, what `lsopa blend`
runs): ingest, init and fit once per pair, then solve, refit and export for every N' and
method. Export's frames (what `lsopa blend` would write) are measured with
:func:`metrics.plausibility`, against A's last and B's first 2 s, and the figures are checked
against the limits below (the acceptance limits of a transition a person would keep): skating,
sinking and speed, the animator's measures (novelty, legs, root dip, seam acceleration; see
:mod:`.animator` and docs/measures.md), the long-transition ones from N' = 60, and stillness,
which is counted apart (``passed`` leaves it out, ``passed_still`` takes it in). The summary gives
each method's count per N', its failures per limit and its worst figures.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import read_yaml
from ..errors import InputError
from ..fileio import atomic_write, write_json
from ..formats.bvh import read_bvh
from ..motion_ops import heading
from ..body import legs, motion_foot_points_cm
from ..skeleton import global_transforms
from . import metrics
from .cases import item_name, positive, suite_methods

# Limits a transition must meet (ratios are to the clips' own 2 s next to it). The figures are
# defined in metrics.plausibility and evaluation/animator.py (docs/measures.md).
LIMITS = {
    "skate": 1.5,          # foot skating in contact, x the larger of the clips'
    "penetration": 1.0,    # % of the figure's height under the ground
    "speed": 1.25,         # largest joint speed, x the clips' largest
    "novelty": 1.1,        # novelty_ratio: an interpolation of the end poses scores <= 1; 10 % more
                           # is still a pose between the clips, beyond it one neither clip has
    "legs": 0.3,           # legs_ratio >= this: shins may come closer than in the clips (a step
                           # across) but under 0.3 of the clips' closest they pass through each other
    "root_dip": 3.0,       # root_dip_pct: 3 % of the height (5 cm) lower than either clip goes is a
                           # knee bend one sees; under it, the ease of a step
    "seam_acc": 1.25,      # seam_acc_ratio: a seam may accelerate like the clips' hardest 1 % and a
                           # quarter more (the speed limit's margin); beyond it the seam pops
    "foot_level": 1.5,     # N' >= LONG_FRAMES: % of height off the clips' lowest-foot level
    "root_speed": 1.5,     # N' >= LONG_FRAMES: largest planar root speed, x the clips'
    "turning": 90.0,       # N' >= LONG_FRAMES: degrees of where the body faces (the heading over
                           # a stride, metrics.facing), unless the clips' headings need more
    "still": 0.5,          # N' >= LONG_FRAMES: still_s may exceed the clips' own longest still run
                           # by half a second (a held pose); longer reads as a frozen body. Reported
                           # apart from the others (it belongs to the next issue): see SEPARATE
}
LONG_FRAMES = 60           # the long-transition limits apply from this N' (2 s at 30 fps)
SKATE_FLOOR_CM = 0.05      # cm/frame of skating no one sees; a still clip's 0.01 is not a bar
SEPARATE = ("still",)      # limits counted on their own, not in "within every limit"

@dataclass
class Pair:
    name: str
    a: str
    b: str
    frames: tuple[int, ...]
    asf_a: str | None = None
    asf_b: str | None = None
    fps_a: float | None = None
    fps_b: float | None = None


def is_pairs_suite(spec) -> bool:
    return isinstance(spec, dict) and "pairs" in spec


def load_pairs(path: str) -> dict:
    """{"pairs": [Pair], "methods": (...), "window": seconds} from a pairs suite YAML file.

    Keys: `data_root` (folder the takes are relative to; itself relative to the suite file),
    `window` (seconds of each clip to compare with, default 2), `methods` (optional list),
    `frames` (N' values for every pair, default [15, 30, 60, 120]), `pairs`: a list of
    {name, a, b, frames (optional), asf_a, asf_b, fps_a, fps_b (optional)}.
    """
    spec = read_yaml(path, "suite")
    if not isinstance(spec.get("pairs"), list) or not spec["pairs"]:
        raise InputError("a pairs suite needs a non-empty 'pairs' list", path)
    unknown = set(spec) - {"data_root", "window", "methods", "frames", "pairs"}
    if unknown:
        raise InputError(f"unknown suite key '{sorted(unknown)[0]}'", path)
    root = (Path(path).parent / str(spec.get("data_root", "."))).resolve()
    window = spec.get("window", 2.0)
    if not positive(window):
        raise InputError(f"suite key 'window' must be seconds > 0, got {window!r}", path)
    default_frames = _frames(spec.get("frames", [15, 30, 60, 120]), "frames", path)
    methods = suite_methods(spec, path)
    pairs: list[Pair] = []
    for k, item in enumerate(spec["pairs"]):
        name = item_name(item, k, {p.name for p in pairs}, "pair", ("name", "a", "b"), path)
        extra = set(item) - {"name", "a", "b", "frames", "asf_a", "asf_b", "fps_a", "fps_b"}
        if extra:
            raise InputError(f"pair '{name}': unknown key '{sorted(extra)[0]}'", path)
        for key in ("a", "b", "asf_a", "asf_b"):
            if key in item and not isinstance(item[key], str):
                raise InputError(f"pair '{name}': '{key}' must be a file path", path)
        for key in ("fps_a", "fps_b"):
            if item.get(key) is not None and not positive(item[key]):
                raise InputError(f"pair '{name}': '{key}' must be a number > 0", path)
        frames = _frames(item["frames"], f"pair '{name}': frames", path) if "frames" in item else default_frames
        at = lambda key: str(root / item[key]) if item.get(key) else None  # noqa: E731
        pairs.append(Pair(name, at("a"), at("b"), frames, at("asf_a"), at("asf_b"),
                          item.get("fps_a"), item.get("fps_b")))
    return {"pairs": pairs, "methods": methods,
            "window": float(window), "data_root": str(root)}


def _frames(value, what: str, path: str) -> tuple[int, ...]:
    if isinstance(value, int) and not isinstance(value, bool):
        value = [value]
    if (not isinstance(value, list) or not value
            or not all(isinstance(v, int) and not isinstance(v, bool) and v >= 1 for v in value)):
        raise InputError(f"suite key '{what}' must be a list of whole numbers >= 1, got {value!r}", path)
    return tuple(value)


def measure_bvh(path, t0: int, t1: int, window_s: float) -> dict:
    """:func:`metrics.plausibility` of the blend in BVH file `path` (transition = frames t0..t1-1)."""
    return measure_motion(read_bvh(str(path)), t0, t1, window_s)


def measure_motion(motion, t0: int, t1: int, window_s: float) -> dict:
    """:func:`metrics.plausibility` of a blend's :class:`~lsopa_cli.skeleton.Motion`. Feet, shins
    and ground come from the hierarchy (:mod:`lsopa_cli.body`), whatever the joints are called."""
    sk = motion.skeleton
    _, pos = global_transforms(sk, motion.rotations, motion.root_positions)
    rest = global_transforms(sk, np.eye(3)[None, None].repeat(sk.n_joints, 1), np.zeros((1, 3)))[1][0]
    headings = np.array([heading(r) for r in motion.rotations[:, 0]])
    leg_list = legs(sk)
    feet = motion_foot_points_cm(sk, motion.rotations, motion.root_positions, leg_list)
    return metrics.plausibility(pos * sk.unit_cm, headings, t0, t1, feet, motion.fps,
                                metrics.figure_height_cm(rest * sk.unit_cm), window_s,
                                shins=[(leg.knee, leg.ankle) for leg in leg_list])


def checks(figures: dict, n_frames: int) -> dict:
    """{limit name: passed} for one transition's figures (the long-transition ones at N' >= 60)."""
    out = {
        "skate": figures["skate_cm"] <= LIMITS["skate"] * max(figures["clips_skate_cm"], SKATE_FLOOR_CM),
        "penetration": figures["penetration_pct"] <= LIMITS["penetration"],
        "speed": figures["speed_ratio"] <= LIMITS["speed"],
        "novelty": figures["novelty_ratio"] <= LIMITS["novelty"],
        "legs": figures["legs_ratio"] >= LIMITS["legs"],
        "root_dip": figures["root_dip_pct"] <= LIMITS["root_dip"],
        "seam_acc": figures["seam_acc_ratio"] <= LIMITS["seam_acc"],
    }
    if n_frames >= LONG_FRAMES:
        out["foot_level"] = figures["foot_level_pct"] <= LIMITS["foot_level"]
        out["root_speed"] = figures["root_speed_ratio"] <= LIMITS["root_speed"]
        out["turning"] = figures["turning_deg"] <= max(LIMITS["turning"], figures["required_turning_deg"] + 1.0)
        out["still"] = figures["still_s"] <= figures["clips_still_s"] + LIMITS["still"]
    return out


def within_limits(check: dict) -> bool:
    """Every limit met, the SEPARATE ones (stillness) aside."""
    return all(ok for k, ok in check.items() if k not in SEPARATE)


def run_pairs(suite: dict, config: dict, out_dir, progress=None) -> dict:
    """Blend every pair at every N' with every method; write cases/<pair>-<N'>/metrics.json,
    summary.json and summary.md; return the summary."""
    from ..pipeline import Chain, ClipInput, with_method

    out = Path(out_dir)
    rows = []
    jobs = [(p, n) for p in suite["pairs"] for n in p.frames]
    done = 0
    for pair in suite["pairs"]:
        chain = Chain(ClipInput(pair.a, pair.asf_a, pair.fps_a), ClipInput(pair.b, pair.asf_b, pair.fps_b))
        for n in pair.frames:
            if progress:
                progress(done, len(jobs), f"{pair.name} N'={n}")
            row = {"name": f"{pair.name}-{n}", "pair": pair.name, "a": Path(pair.a).name,
                   "b": Path(pair.b).name, "frames": n, "methods": {}}
            for method in suite["methods"]:
                frames = chain.run(with_method(config, method, n))["frames"]
                t0 = frames.counts["a"]
                figures = measure_motion(frames.motion(), t0, t0 + frames.counts["transition"], suite["window"])
                figures = {k: round(float(v), 4) for k, v in figures.items()}
                row["methods"][method] = {**figures, "checks": checks(figures, n)}
            (out / "cases" / row["name"]).mkdir(parents=True, exist_ok=True)
            write_json(out / "cases" / row["name"] / "metrics.json", row)
            rows.append(row)
            done += 1
    if progress:
        progress(len(jobs), len(jobs), "done")
    summary = {"kind": "pairs", "cases": rows, "limits": LIMITS, "long_frames": LONG_FRAMES,
               "methods": summarise_pairs(rows, suite["methods"])}
    write_json(out / "summary.json", summary)
    with atomic_write(out / "summary.md") as fh:
        fh.write(pairs_markdown(summary, suite["methods"]))
    return summary


# The worst figure of each measure over the cases, and whether the worst is the largest or the
# smallest value (the legs ratio fails low).
WORST = {"skate_ratio": max, "penetration_pct": max, "speed_ratio": max, "novelty_ratio": max,
         "legs_ratio": min, "root_dip_pct": max, "seam_acc_ratio": max, "foot_level_pct": max,
         "root_speed_ratio": max, "turning_deg": max, "still_excess_s": max}


def _derived(f: dict) -> dict:
    """The figures with the two the limits compare to the clips': skating x the clips' (floored as
    in :func:`checks`) and seconds of stillness beyond the clips' own."""
    return {**f, "skate_ratio": f["skate_cm"] / max(f["clips_skate_cm"], SKATE_FLOOR_CM),
            "still_excess_s": f["still_s"] - f["clips_still_s"]}


def summarise_pairs(rows: list[dict], methods) -> dict:
    """Per method: cases within every limit (stillness apart: ``passed_still`` counts it too),
    failures per limit, the same per N', and the worst figures."""
    out = {}
    for m in methods:
        figs = [r["methods"][m] for r in rows]
        fails = {k: sum(not f["checks"][k] for f in figs if k in f["checks"]) for k in LIMITS}
        by_frames = {}
        for n in sorted({r["frames"] for r in rows}):
            sub = [r["methods"][m] for r in rows if r["frames"] == n]
            by_frames[str(n)] = {
                "cases": len(sub),
                "passed": sum(within_limits(f["checks"]) for f in sub),
                "passed_still": sum(all(f["checks"].values()) for f in sub),
                "failures": {k: sum(not f["checks"][k] for f in sub if k in f["checks"]) for k in LIMITS}}
        derived = [_derived(f) for f in figs]
        out[m] = {
            "cases": len(figs),
            "passed": sum(within_limits(f["checks"]) for f in figs),
            "passed_still": sum(all(f["checks"].values()) for f in figs),
            "failures": fails,
            "by_frames": by_frames,
            "worst": {k: round(float(pick(d[k] for d in derived)), 4) for k, pick in WORST.items()},
            "mean_skate_cm": round(float(np.mean([f["skate_cm"] for f in figs])), 4),
            "mean_clips_skate_cm": round(float(np.mean([f["clips_skate_cm"] for f in figs])), 4),
        }
    return out


def pairs_markdown(summary: dict, methods) -> str:
    lines = ["| case | method | skating cm/frame (clips) | under ground % | joint speed x | novelty x | "
             "legs x | root dip % | seam acc x | foot level % | root speed x | turning deg (needed) | "
             "still s (clips) | ok |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    for r in summary["cases"]:
        for m in methods:
            f = r["methods"][m]
            bad = [k for k, ok in f["checks"].items() if not ok]
            star = "" if r["frames"] >= LONG_FRAMES else "*"
            lines.append(
                f"| {r['name']} | {m} | {f['skate_cm']:.3f} ({f['clips_skate_cm']:.3f}) | {f['penetration_pct']:.2f} | "
                f"{f['speed_ratio']:.2f} | {f['novelty_ratio']:.2f} | {f['legs_ratio']:.2f} | "
                f"{f['root_dip_pct']:.2f} | {f['seam_acc_ratio']:.2f} | {f['foot_level_pct']:.2f}{star} | "
                f"{f['root_speed_ratio']:.2f}{star} | "
                f"{f['turning_deg']:.0f} ({f['required_turning_deg']:.0f}){star} | "
                f"{f['still_s']:.2f} ({f['clips_still_s']:.2f}){star} | "
                f"{'yes' if not bad else 'no: ' + ', '.join(bad)} |")
    sep = ", ".join(SEPARATE)
    lines += ["", f"* not checked below N' = {LONG_FRAMES}.", "",
              f"Within every limit: all but {sep} (counted apart, in its own column and in "
              f"'with {sep}').", "",
              "| method | N' | within every limit | with " + sep + " | " + " | ".join(LIMITS) + " |",
              "|---|---|---:|---:|" + "---:|" * len(LIMITS)]
    for m in methods:
        s = summary["methods"][m]
        for n, b in s["by_frames"].items():
            lines.append(f"| {m} | {n} | {b['passed']}/{b['cases']} | {b['passed_still']}/{b['cases']} | "
                         + " | ".join(str(b["failures"][k]) for k in LIMITS) + " |")
        lines.append(f"| {m} | all | {s['passed']}/{s['cases']} | {s['passed_still']}/{s['cases']} | "
                     + " | ".join(str(s["failures"][k]) for k in LIMITS) + " |")
    lines += ["", "| method | " + " | ".join(f"{k} ({'min' if p is min else 'max'})" for k, p in WORST.items()) + " |",
              "|---|" + "---:|" * len(WORST)]
    for m in methods:
        w = summary["methods"][m]["worst"]
        lines.append(f"| {m} | " + " | ".join(f"{w[k]:.2f}" for k in WORST) + " |")
    return "\n".join(lines) + "\n"
