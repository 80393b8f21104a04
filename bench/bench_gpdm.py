"""CPU time of one GPDM objective + gradient evaluation against its exact-gradient floor (a
script, not a test).

    python bench/bench_gpdm.py [--repeats R] [--before CHECKOUT]

N = 120, 240, 480 latents, q = 3, D = 69 (the CMU skeleton's channels after PCA's input), two
sequences of N/2 frames; BLAS on one thread. Minimum CPU time of R evaluations (scaled by
(240/N)^2), each mode in a fresh subprocess so the thread setting is read before numpy loads.

floor: what any exact gradient must do at least - both Cholesky factors (of fresh copies, as
the objective's K is rebuilt each call), both inverses (LAPACK potri) and the two GEMMs of the
observation gradient, K^-1 Y and its outer product (the dynamics' are O(N^2 q), included).
--before times another checkout's objective too (make bench passes the commit before this
work). GPy's GPLVM (one GP only, no dynamics) is timed when GPy is installed, else skipped.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

SIZES = (120, 240, 480)
Q, D = 3, 69
ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def problem(n, rng):
    import numpy as np
    # smooth latent paths and poses, like a fitted model's (values barely matter for time)
    X = np.cumsum(rng.standard_normal((n, Q)), axis=0) * 0.1
    Y = np.tanh(X @ rng.standard_normal((Q, D))) + 0.05 * rng.standard_normal((n, D))
    return X, Y - Y.mean(axis=0)


def best(f, reps: int) -> float:
    import time
    for _ in range(3):   # warm-up: first calls pay for imports, page faults
        f()
    times = []
    for _ in range(reps):
        t0 = time.process_time()
        f()
        times.append(time.process_time() - t0)
    return 1e3 * min(times)


def worker(root: str, repeats: int, what: str) -> None:
    """Print one JSON object {N: ms} for `what` in (objective, floor, gpy)."""
    sys.path.insert(0, root)
    import numpy as np

    rng = np.random.default_rng(0)
    out = {}
    for n in SIZES:
        X, Y = problem(n, rng)
        reps = max(10, int(repeats * (240 / n) ** 2))
        if what == "objective":
            from lsopa_cli.models.gpdm import GPDMObjective
            obj = GPDMObjective(Y, [0, n // 2], lam=D / Q)
            theta = obj.pack(X, [0.9, 1.0, 0.1, np.e], [1.0, np.e], np.ones(D))
            out[n] = best(lambda: obj.log_value_and_grad(theta, Q), reps)
        elif what == "floor":
            from scipy.linalg import blas, lapack
            r2 = ((X[:, None] - X[None]) ** 2).sum(-1)
            K = np.exp(-0.5 * r2) + np.eye(n) / np.e
            M = n - 2
            Kx = 0.9 * np.exp(-0.5 * r2[:M, :M]) + 0.1 * X[:M] @ X[:M].T + np.eye(M) / np.e
            YF, XoF = np.asfortranarray(Y), np.asfortranarray(X[1:M + 1])

            def floor():
                for A, R in ((K, YF), (Kx, XoF)):
                    c, _ = lapack.dpotrf(A, lower=1, clean=1)     # copies A, as a fresh K
                    inv, _ = lapack.dpotri(c, lower=1, overwrite_c=1)
                    B = blas.dgemm(1.0, inv, R)
                    blas.dgemm(1.0, B, B, trans_b=1)
            out[n] = best(floor, reps)
        elif what == "gpy":
            try:
                import GPy
            except ImportError:
                print(json.dumps(None))
                return
            m = GPy.models.GPLVM(Y, Q, X=X.copy())
            x = m.optimizer_array.copy()
            out[n] = best(lambda: m._objective_grads(x), reps)
    print(json.dumps(out))


def run(root: str, repeats: int, what: str):
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1",
               LSOPA_BLAS_THREADS="1")
    res = subprocess.run([sys.executable, os.path.abspath(__file__), "--worker", what, "--root", root,
                          "--repeats", str(repeats)], env=env, capture_output=True, text=True)
    if res.returncode != 0:
        return None
    data = json.loads(res.stdout.strip().splitlines()[-1])
    return None if data is None else {int(k): v for k, v in data.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=100, help="evaluations at N=240 (scaled by 1/N^2)")
    ap.add_argument("--before", help="a checkout whose objective to time beside this one")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--root", default=ROOT, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker(args.root, args.repeats, args.worker)
        return
    after = run(ROOT, args.repeats, "objective")
    floor = run(ROOT, args.repeats, "floor")
    before = run(args.before, args.repeats, "objective") if args.before else None
    gpy = run(ROOT, args.repeats, "gpy")
    print(f"GPDM objective + gradient, q={Q}, D={D}, two sequences, 1 BLAS thread; CPU ms, min of runs")
    print(f"{'N':>5} {'before':>8} {'after':>8} {'floor':>8} {'after/floor':>12} {'GPy GPLVM':>10}")
    for n in SIZES:
        b = f"{before[n]:8.2f}" if before else f"{'-':>8}"
        g = f"{gpy[n]:10.2f}" if gpy else f"{'(no GPy)':>10}"
        print(f"{n:>5} {b} {after[n]:8.2f} {floor[n]:8.2f} {after[n] / floor[n]:12.2f} {g}")
    worst = max(after[n] / floor[n] for n in (240, 480))
    print(f"target: at most 1.5x the floor at N = 240 and 480: worst {worst:.2f}x -> "
          f"{'met' if worst <= 1.5 else 'NOT met'}")


if __name__ == "__main__":
    main()
