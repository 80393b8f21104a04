"""Benchmark (not a test): start-up, I/O, the GPDM objective and blend times, BEFORE and AFTER
the speed work, in one run.

    python bench/bench_speed.py [--before REV] [--repeats R] [--parts io,startup,objective,blends]

BEFORE is the commit before this work (BEFORE_REV), checked out for the run in a temporary
`git worktree` and run with its own python path (PYTHONPATH and the working directory set to
it, so its lsopa_cli is the one imported); AFTER is this checkout. Both run as fresh processes
with BLAS on one thread (OMP_NUM_THREADS=1) and their compiled bytecode cached, each tree in
its own temporary cache (PYTHONPYCACHEPREFIX; an environment with PYTHONDONTWRITEBYTECODE set
would otherwise compile every module from source on every run, which an installed lsopa does
not), after one untimed run that fills it. The machine may be shared: every figure is the
minimum of R runs, wall time and the process's own CPU time (user + system) side by side, and
only figures from the same run are compared. "bytes" says whether the two blends' files are
identical (a commit between BEFORE and AFTER that changes the output on purpose makes them
differ; this work alone keeps the default method's bytes).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CMU = ROOT.parent / "shared" / "data" / "cmu"
# The commit the speed work (a one-second blend, start-up, I/O, objective, tests) was asked at:
# its blends fit the GPDM for every method and import scipy, h5py and every stage up front.
# (a8d04e0, half way through that work, is the other useful --before.)
BEFORE_REV = "d36f193"
# (name, clip A, clip B, extra blend options)
BLENDS = [
    ("02_01.amc -> 02_05.amc", CMU / "02/02_01.amc", CMU / "02/02_05.amc", []),
    ("samples walk.bvh -> swing.bvh", ROOT / "data_samples/walk.bvh", ROOT / "data_samples/swing.bvh", []),
    ("11_01.bvh -> 10_01.bvh", CMU / "11/11_01.bvh", CMU / "10/10_01.bvh", []),
    ("02_01 -> 02_05 --method lsopa", CMU / "02/02_01.amc", CMU / "02/02_05.amc", ["--method", "lsopa"]),
]
# The targets: these default-method blends within 1 s of wall time (and 0.35x BEFORE's); --method lsopa no slower.
TARGET_S = 1.0
TARGETS = ("02_01.amc -> 02_05.amc", "samples walk.bvh -> swing.bvh")
PARTS = ("io", "startup", "objective", "blends")
THREADS = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def timed(cmd, cwd, env, repeats: int) -> tuple[float, float]:
    """(min wall s, min CPU s of the child) over repeats of cmd; raises if it fails."""
    walls, cpus = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        _, status, usage = os.wait4(proc.pid, 0)
        walls.append(time.perf_counter() - t0)
        err = proc.stderr.read().decode(errors="replace")
        proc.stderr.close()
        proc.returncode = os.waitstatus_to_exitcode(status)
        if proc.returncode != 0:
            raise RuntimeError(f"{' '.join(map(str, cmd))} failed:\n{err}")
        cpus.append(usage.ru_utime + usage.ru_stime)
    return min(walls), min(cpus)


CACHE = Path(tempfile.mkdtemp(prefix="lsopa-bench-pycache-"))


def env_for(checkout: Path) -> dict:
    env = dict(os.environ, **THREADS, PYTHONPATH=str(checkout),
               PYTHONPYCACHEPREFIX=str(CACHE / checkout.name / str(abs(hash(str(checkout))))))
    env.pop("LSOPA_BLAS_THREADS", None)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def startup(trees: dict, repeats: int) -> None:
    py = sys.executable
    print(f"\n== start-up: wall / CPU seconds, min of {repeats}")
    base = {"python -c pass": [py, "-c", "pass"], "python -c 'import numpy'": [py, "-c", "import numpy"],
            "numpy + scipy.linalg": [py, "-c", "import numpy, scipy.linalg"]}
    for name, cmd in base.items():
        w, c = timed(cmd, ROOT, env_for(ROOT), repeats)
        print(f"{name:34s} {w:6.3f} / {c:6.3f}")
    print(f"{'':34s} {'before':>15s} {'after':>15s}")
    for name, args in (("lsopa --version", ["--version"]), ("lsopa --help", ["--help"]), ("lsopa config", ["config"])):
        row = []
        for tree in trees.values():
            w, c = timed([py, "-m", "lsopa_cli", *args], tree, env_for(tree), repeats)
            row.append(f"{w:6.3f} / {c:6.3f}")
        print(f"{name:34s} {row[0]:>15s} {row[1]:>15s}")


def blends(trees: dict, repeats: int) -> None:
    py = sys.executable
    print(f"\n== lsopa blend (default method unless named): wall / CPU seconds, min of {repeats}")
    print(f"{'case':34s} {'before':>15s} {'after':>15s} {'after/before':>13s}")
    walls = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, a, b, extra in BLENDS:
            if not (a.exists() and b.exists()):
                print(f"{name:34s} skipped (no {a if not a.exists() else b})")
                continue
            cmds = {label: [py, "-m", "lsopa_cli", "blend", str(a), str(b), "-o", f"{tmp}/{label}.bvh", "--quiet",
                            *extra] for label in trees}
            for label, tree in trees.items():
                timed(cmds[label], tree, env_for(tree), 1)     # untimed: fills the bytecode cache
            # before and after in turn, so that a change in the machine's load falls on both
            runs = {label: [] for label in trees}
            for _ in range(repeats):
                for label, tree in trees.items():
                    runs[label].append(timed(cmds[label], tree, env_for(tree), 1))
            res = {label: (min(w for w, _ in r), min(c for _, c in r)) for label, r in runs.items()}
            same = Path(f"{tmp}/before.bvh").read_bytes() == Path(f"{tmp}/after.bvh").read_bytes()
            bw, bc = res["before"]
            aw, ac = res["after"]
            walls[name] = (bw, aw)
            print(f"{name:34s} {bw:6.2f} / {bc:6.2f} {aw:6.2f} / {ac:6.2f} {ac / bc:12.2f}x"
                  f"  bytes {'same' if same else 'differ'}")
    for name in TARGETS:
        if name in walls:
            aw = walls[name][1]
            print(f"target: {name} within {TARGET_S:.1f} s wall -> {aw:.2f} s, {'met' if aw <= TARGET_S else 'NOT met'}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", default=BEFORE_REV, help=f"the commit to compare with (default {BEFORE_REV})")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--parts", default=",".join(PARTS), help=f"which figures, of {','.join(PARTS)} (default all)")
    args = ap.parse_args()
    parts = args.parts.split(",")
    if not set(parts) <= set(PARTS):
        ap.error(f"--parts: one or more of {','.join(PARTS)}")
    tmp = Path(tempfile.mkdtemp(prefix="lsopa-before-"))
    before = tmp / "tree"
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(before), args.before],
                   check=True, capture_output=True)
    try:
        trees = {"before": before, "after": ROOT}
        print(f"before = {args.before} (temporary worktree {before}); after = {ROOT}")
        if "io" in parts:
            print("\n== I/O, after")
            sys.stdout.flush()
            subprocess.run([sys.executable, str(ROOT / "bench/bench_io.py"), "--repeats", str(args.repeats)],
                           env=env_for(ROOT), check=True)
            print("\n== I/O, before")
            sys.stdout.flush()
            subprocess.run([sys.executable, str(ROOT / "bench/bench_io.py"), "--repeats", str(args.repeats),
                            "--root", str(before)], env=env_for(before), check=True)
        if "startup" in parts:
            startup(trees, max(5, 2 * args.repeats))
        if "objective" in parts:
            print("\n== objective")
            sys.stdout.flush()
            subprocess.run([sys.executable, str(ROOT / "bench/bench_gpdm.py"), "--before", str(before)],
                           env=env_for(ROOT), check=True)
        if "blends" in parts:
            blends(trees, args.repeats)
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(before)],
                       capture_output=True)
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.rmtree(CACHE, ignore_errors=True)


if __name__ == "__main__":
    main()
