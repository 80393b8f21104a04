"""Wall time of one GPDM objective + gradient evaluation (a script, not a test).

    python bench/bench_gpdm.py [--repeats R]

N = 120, 240, 480 latents, q = 3, D = 90, two sequences (A, B of N/2 frames each); median over
repeats (mean shown too), once with single-threaded BLAS and once with the libraries' default thread count.
BLAS reads its thread count when it is loaded, so each mode runs in a fresh subprocess with the
environment set before numpy is imported (threadpoolctl is not a dependency).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

SIZES = (120, 240, 480)
Q, D = 3, 90
TARGET_N, TARGET_MS = 240, 6.0
THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def worker(repeats: int) -> None:
    """Time the evaluations in this process; print one JSON object {N: [median ms, mean ms]}."""
    import time

    import numpy as np

    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    from lsopa_cli.models.gpdm import GPDMObjective

    rng = np.random.default_rng(0)
    out = {}
    for n in SIZES:
        # smooth latent paths and poses, like a fitted model's (values barely matter for time)
        X = np.cumsum(rng.standard_normal((n, Q)), axis=0) * 0.1
        Y = np.tanh(X @ rng.standard_normal((Q, D))) + 0.05 * rng.standard_normal((n, D))
        Y -= Y.mean(axis=0)
        obj = GPDMObjective(Y, [0, n // 2], lam=D / Q)
        theta = obj.pack(X, [0.9, 1.0, 0.1, np.e], [1.0, np.e], np.ones(D))
        reps = max(10, int(repeats * (240 / n) ** 2))
        for _ in range(5):  # warm-up: first calls pay for imports, page faults, thread start
            obj.log_value_and_grad(theta, Q)
        times = []
        for _ in range(reps):
            t0 = time.perf_counter()
            obj.log_value_and_grad(theta, Q)
            times.append(time.perf_counter() - t0)
        out[n] = [1e3 * float(np.median(times)), 1e3 * float(np.mean(times))]
    print(json.dumps(out))


def run_mode(single: bool, repeats: int) -> dict[int, list[float]]:
    env = {k: v for k, v in os.environ.items() if k not in THREAD_VARS}
    # Set both modes explicitly: importing lsopa_cli pins the BLAS to one thread unless
    # LSOPA_BLAS_THREADS says otherwise, so "default" must say what BLAS would otherwise use
    # (one thread per core).
    env.update({k: "1" if single else str(os.cpu_count() or 1) for k in THREAD_VARS})
    env["LSOPA_BLAS_THREADS"] = env[THREAD_VARS[0]]
    res = subprocess.run(
        [sys.executable, os.path.abspath(__file__), "--worker", "--repeats", str(repeats)],
        env=env, capture_output=True, text=True, check=True,
    )
    return {int(k): v for k, v in json.loads(res.stdout.strip().splitlines()[-1]).items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=200, help="evaluations at N=240 (scaled by 1/N^2)")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker(args.repeats)
        return
    single = run_mode(True, args.repeats)
    default = run_mode(False, args.repeats)
    print(f"GPDM objective + gradient, q={Q}, D={D}, two sequences; ms per evaluation")
    print(f"(cpu count {os.cpu_count()}; default = BLAS's own default, one thread per core; a mean far above the")
    print(" median means stalls: BLAS threads waiting for a busy core)")
    print(f"{'N':>6} {'1 thread':>10} {'(mean)':>8} {'default':>10} {'(mean)':>8}")
    for n in SIZES:
        print(f"{n:>6} {single[n][0]:>10.2f} {single[n][1]:>8.2f} {default[n][0]:>10.2f} {default[n][1]:>8.2f}")
    t = single[TARGET_N][0]
    print(f"target: N={TARGET_N}, 1 thread median < {TARGET_MS:g} ms: {t:.2f} ms -> "
          f"{'met' if t < TARGET_MS else 'NOT met'}")


if __name__ == "__main__":
    main()
