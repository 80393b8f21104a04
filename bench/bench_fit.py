"""Benchmark (not a test): GPDM fit and refit time, the converged default against the earlier
capped plain MAP (configs/paper.yaml's fit), on the real pairs of bench_blend.py; then long
contexts, the exact fit against the sparse one (fit.approximation: sparse).

    python bench/bench_fit.py [--long-only] [--no-long]

Run with `make bench`. For each pair: ingest and init once (pipeline.Chain), then fit (and the
LSOPA solve and refit) under both settings; prints wall time, iterations and stop reason.
Long contexts: 02_05 -> 02_06 with context_a = context_b = 150 and 300 frames (N = 300, 600),
the fit stage exact and sparse (fit.inducing latents); prints wall and CPU time, iterations,
stop reason, the fit's own objective per frame and the EXACT objective per frame at its result
(for the sparse fit that is the figure comparable with the exact fit's).
"""

from __future__ import annotations

import argparse
import copy
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from lsopa_cli.blas import pin_threads  # noqa: E402

pin_threads()   # one BLAS thread, as the lsopa command runs it; before numpy is imported

from lsopa_cli.config import load_config  # noqa: E402
from lsopa_cli.pipeline import Chain, ClipInput, with_method  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CMU = ROOT.parent / "shared" / "data" / "cmu"
PAIRS = [("02_01 -> 02_05", CMU / "02/02_01.amc", CMU / "02/02_05.amc"),
         ("05_01 -> 05_02", CMU / "05/05_01.amc", CMU / "05/05_02.amc"),
         ("11_01.bvh -> 10_01.bvh", CMU / "11/11_01.bvh", CMU / "10/10_01.bvh")]
LONG_PAIR = ("02_05 -> 02_06", CMU / "02/02_05.amc", CMU / "02/02_06.amc")   # 463 and 558 model frames
LONG_CONTEXTS = (150, 300)


def long_contexts() -> None:
    from lsopa_cli.models.objective import GPDMObjective
    from lsopa_cli.stage_data import gpdm_options

    name, a_path, b_path = LONG_PAIR
    if not (a_path.exists() and b_path.exists()):
        print(f"long contexts: {name} skipped (no CMU data)")
        return
    base = with_method(load_config(None), "lsopa")
    print(f"\nLong contexts, {name}: fit stage, exact against sparse (fit.inducing = {base['fit']['inducing']}); "
          "L/N = objective per frame, exact L/N = the exact objective at the fit's result")
    print(f"{'N':>5s} {'fit':>7s} {'wall s':>7s} {'cpu s':>6s} {'iters':>6s} {'stop':>10s} {'L/N':>9s} {'exact L/N':>10s}")
    chain = Chain(ClipInput(a_path), ClipInput(b_path), warn=lambda msg: None)
    for ctx in LONG_CONTEXTS:
        for approximation in ("exact", "sparse"):
            cfg = copy.deepcopy(base)
            cfg["init"].update(context_a=ctx, context_b=ctx)
            cfg["fit"]["approximation"] = approximation
            init = chain.run(cfg, until="init")["init"]
            t0, c0 = time.perf_counter(), time.process_time()
            m = chain.run(cfg, until="fit")["model"]
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            n = len(m.Y)
            opts = gpdm_options(cfg, m.Y.shape[1], m.X.shape[1])
            exact = GPDMObjective(m.Y - m.mean, init.starts, opts["lam"], opts["kappa"]).value(m.X, m.alpha, m.beta, m.w)
            label = approximation if m.inducing is None else f"M={m.inducing}"
            print(f"{n:5d} {label:>7s} {wall:7.2f} {cpu:6.2f} {m.n_iter:6d} {m.stop_reason:>10s} "
                  f"{m.objective / n:9.3f} {exact / n:10.3f}", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--long-only", action="store_true", help="only the long-context table")
    ap.add_argument("--no-long", action="store_true", help="skip the long-context table")
    args = ap.parse_args()
    if not args.long_only:
        pairs()
    if not args.no_long:
        long_contexts()


def pairs() -> None:
    default = load_config(None)
    before = load_config(ROOT / "configs" / "paper.yaml")
    print("GPDM fit + LSOPA refit (one process, 1 BLAS thread)")
    print(f"{'pair':24s} {'setting':28s} {'fit s':>6s} {'iters':>6s} {'stop':>10s} {'refit s':>8s} {'iters':>6s} {'stop':>10s}")
    quiet = lambda msg: None  # noqa: E731
    for name, a_path, b_path in PAIRS:
        if not (a_path.exists() and b_path.exists()):
            print(f"{name:24s} skipped (no CMU data)")
            continue
        chain = Chain(ClipInput(a_path), ClipInput(b_path), warn=quiet)
        for label, cfg in (("converged (fit.kernels fixed)", default), ("before: capped plain MAP", before)):
            cfg = with_method(cfg, "lsopa")
            chain.run(cfg, until="init")
            t0 = time.perf_counter()
            m = chain.run(cfg, until="fit")["model"]
            t_fit = time.perf_counter() - t0
            t0 = time.perf_counter()
            r = chain.run(cfg, until="refit")["refit"].model
            t_refit = time.perf_counter() - t0
            print(f"{name:24s} {label:28s} {t_fit:6.2f} {m.n_iter:6d} {m.stop_reason:>10s} "
                  f"{t_refit:8.2f} {r.n_iter:6d} {r.stop_reason:>10s}")


if __name__ == "__main__":
    main()
