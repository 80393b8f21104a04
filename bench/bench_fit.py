"""Benchmark (not a test): GPDM fit and refit time, the converged default against the earlier
capped plain MAP (configs/paper.yaml's fit), on the real pairs of bench_blend.py.

Run with `make bench`. For each pair: ingest and init once (pipeline.Chain), then fit (and the
LSOPA solve and refit) under both settings; prints wall time, iterations and stop reason.
"""

from __future__ import annotations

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


def main() -> None:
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
