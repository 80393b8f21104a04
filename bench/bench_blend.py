"""Benchmark (not a test): wall time of `lsopa blend` on the samples and on real CMU takes.

Run with `make bench`. Each case runs the installed `lsopa` command in a fresh process, as a
user would, and reports the best and median of a few runs. Target: 02_01 -> 02_05 under 5 s.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CMU = ROOT.parent / "shared" / "data" / "cmu"
LSOPA = str(Path(sys.executable).with_name("lsopa"))
CASES = [
    ("samples walk.bvh -> swing.bvh", ROOT / "data_samples/walk.bvh", ROOT / "data_samples/swing.bvh"),
    ("samples walk.amc -> swing.bvh", ROOT / "data_samples/walk.amc", ROOT / "data_samples/swing.bvh"),
    ("CMU 02_01.amc -> 02_05.amc", CMU / "02/02_01.amc", CMU / "02/02_05.amc"),
    ("CMU 05_01.amc -> 05_02.amc", CMU / "05/05_01.amc", CMU / "05/05_02.amc"),
    ("CMU 11_01.bvh -> 10_01.bvh", CMU / "11/11_01.bvh", CMU / "10/10_01.bvh"),
]
REPEATS = 3
TARGET = ("CMU 02_01.amc -> 02_05.amc", 5.0)


def main() -> None:
    print(f"lsopa blend wall time ({REPEATS} runs each, fresh process, default config)")
    print(f"{'case':34s} {'best s':>8s} {'median s':>9s}")
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, a, b in CASES:
            if not (a.exists() and b.exists()):
                print(f"{name:34s} skipped (no {a if not a.exists() else b})")
                continue
            times = []
            for _ in range(REPEATS):
                t0 = time.perf_counter()
                subprocess.run([LSOPA, "blend", str(a), str(b), "-o", f"{tmp}/out.bvh", "--quiet"],
                               check=True, capture_output=True)
                times.append(time.perf_counter() - t0)
            results[name] = min(times)
            print(f"{name:34s} {min(times):8.2f} {statistics.median(times):9.2f}")
    name, limit = TARGET
    if name in results:
        verdict = "met" if results[name] < limit else "NOT met"
        print(f"target: {name} under {limit:.0f} s -> {results[name]:.2f} s, {verdict}")


if __name__ == "__main__":
    main()
