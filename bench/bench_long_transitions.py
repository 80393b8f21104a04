"""Long transitions on a pairs suite, measured in memory (no model fit, no BVH written): for each
pair and N', the default method's transition as `lsopa blend` makes it (solve's fill, then the
finishing step), its stillness against the clips' own, the pairs suite's limits, and the time.

still_s: the longest run of transition frames whose mean joint speed (root included) is under
STILL_FRACTION of the figure's height per second; clips_still_s: the same over A's last and B's
first `window` seconds (the larger). A transition "freezes" when still_s > clips_still_s + 0.5.

    python bench/bench_long_transitions.py [SUITE.yaml] [--frames 60,120] [--method continuation]
        [--library DIR] [--no-graph]
Needs the suite's data (../shared/data/cmu for configs/suites/pairs.yaml); skips otherwise.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lsopa_cli.config import DEFAULTS  # noqa: E402
from lsopa_cli.evaluation import metrics  # noqa: E402
from lsopa_cli.evaluation.pairs import checks, load_pairs  # noqa: E402
from lsopa_cli.finishing import finish_transition  # noqa: E402
from lsopa_cli.motion_ops import heading  # noqa: E402
from lsopa_cli.skeleton import foot_joints, global_transforms  # noqa: E402
from lsopa_cli.stages.ingest import ingest  # noqa: E402
from lsopa_cli.transition import methods  # noqa: E402
from lsopa_cli.transition.gap import blend_gap, transition_frame_count  # noqa: E402

STILL_FRACTION = 0.03   # of the figure's height per second: the "standing still"
FREEZE_SLACK_S = 0.5    # a transition may stand still this much longer than the clips do


def longest_still_s(positions_cm, fps, height_cm) -> float:
    """Longest run (s) of frames whose mean joint speed from the frame before is under the bar."""
    speed = np.linalg.norm(np.diff(positions_cm, axis=0), axis=-1).mean(-1) * fps
    still = speed < STILL_FRACTION * height_cm
    best = run = 0
    for s in still:
        run = run + 1 if s else 0
        best = max(best, run)
    return best / fps


def measure(a, gap, rots, pos, window_s=2.0) -> dict:
    sk = a.skeleton
    all_rot = np.concatenate([gap.a_rotations, rots, gap.b_rotations])
    all_pos = np.concatenate([gap.a_root, pos, gap.b_root])
    p = global_transforms(sk, all_rot, all_pos)[1] * sk.unit_cm
    rest = global_transforms(sk, np.eye(3)[None, None].repeat(sk.n_joints, 1), np.zeros((1, 3)))[1][0]
    height = metrics.figure_height_cm(rest * sk.unit_cm)
    t0, t1 = len(gap.a_rotations), len(gap.a_rotations) + len(rots)
    fig = metrics.plausibility(p, heading(all_rot[:, 0]), t0, t1, foot_joints(sk.names), a.fps, height, window_s)
    w = int(round(window_s * a.fps))
    fig["still_s"] = longest_still_s(p[t0 - 1:t1], a.fps, height)
    fig["clips_still_s"] = max(longest_still_s(p[max(0, t0 - w):t0], a.fps, height),
                               longest_still_s(p[t1:t1 + w], a.fps, height))
    return fig


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("suite", nargs="?", default=str(ROOT / "configs" / "suites" / "pairs.yaml"))
    ap.add_argument("--frames", default="60,120")
    ap.add_argument("--method", default="continuation")
    ap.add_argument("--library", default=None)
    ap.add_argument("--no-graph", action="store_true", help="the method as it was before the motion graph")
    args = ap.parse_args()
    if args.no_graph:
        import dataclasses
        from lsopa_cli.transition import motion_graph
        motion_graph.PARAMS = dataclasses.replace(motion_graph.PARAMS, min_gap_s=float("inf"))
    try:
        suite = load_pairs(args.suite)
    except Exception as exc:  # noqa: BLE001
        print(f"skipped: {exc}")
        return 0
    if not Path(suite["data_root"]).is_dir():
        print(f"skipped: no {suite['data_root']}")
        return 0
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    frames = [int(f) for f in args.frames.split(",")]
    method = methods.get(args.method)
    lib = None
    rows = []
    print(f"{'case':28s} {'still':>6s} {'clips':>6s} {'skate':>6s} {'(clips)':>7s} {'speed':>6s} "
          f"{'level%':>6s} {'rootx':>6s} {'turn':>5s} {'s':>5s}  failed")
    for pair in suite["pairs"]:
        a = ingest(pair.a, DEFAULTS, asf=pair.asf_a, fps=pair.fps_a)[0].motion
        b = ingest(pair.b, DEFAULTS, asf=pair.asf_b, fps=pair.fps_b)[0].motion
        for n in frames:
            k = transition_frame_count(n, DEFAULTS["init"]["model_fps"], a.fps)
            t = time.perf_counter()
            gap = blend_gap(a, b, k)
            if args.library:
                from lsopa_cli.graph_library import library_graph
                t_lib = time.perf_counter()
                lib, path, built = library_graph(args.library, a.skeleton)
                print(f"library graph {'built' if built else 'read from cache'} in "
                      f"{time.perf_counter() - t_lib:.1f} s ({sum(len(r) for r in lib.rotations)} frames): {path}")
                t = time.perf_counter()
                gap.library = lib
            rots, pos = method.fill(gap)
            rots, pos = finish_transition(gap, rots, pos)
            dt = time.perf_counter() - t
            fig = measure(a, gap, rots, pos, suite["window"])
            ok = checks(fig, n)
            freeze = fig["still_s"] <= fig["clips_still_s"] + FREEZE_SLACK_S
            failed = [c for c, v in ok.items() if not v] + ([] if freeze else ["STILL"])
            rows.append((n, fig, ok, freeze))
            print(f"{pair.name + '-' + str(n):28s} {fig['still_s']:6.2f} {fig['clips_still_s']:6.2f} "
                  f"{fig['skate_cm']:6.3f} {fig['clips_skate_cm']:7.3f} {fig['speed_ratio']:6.2f} "
                  f"{fig['foot_level_pct']:6.2f} {fig['root_speed_ratio']:6.2f} {fig['turning_deg']:5.0f} "
                  f"{dt:5.2f}  {','.join(failed)}", flush=True)
    for n in frames:
        sel = [r for r in rows if r[0] == n]
        print(f"N'={n}: freeze ok {sum(r[3] for r in sel)}/{len(sel)}, other limits ok "
              f"{sum(all(r[2].values()) for r in sel)}/{len(sel)}, mean still {np.mean([r[1]['still_s'] for r in sel]):.2f} s "
              f"(clips {np.mean([r[1]['clips_still_s'] for r in sel]):.2f} s), max still {max(r[1]['still_s'] for r in sel):.2f} s")
    print(f"all: other limits ok {sum(all(r[2].values()) for r in rows)}/{len(rows)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
