"""Planning a library's batch: a library of N generated short clips (copies of the walk sample
cut to 30 frames, each moved a little so every file differs), then the wall time of

    lsopa pairs LIB --all -o pairs.txt        (N x (N-1) ordered pairs)
    make -n batch PAIRS=pairs.txt             (rules, content stamps, part files and make's plan)
    snakemake -n ...                          (the workflow's plan: the same, in its own build folder)

each engine's plan twice: into an empty build folder, then again (the stamps and part files
there, nothing rewritten), and the total of the first three (the goal: under 30 s for 1,000 clips).

Usage: python bench/bench_library_plan.py [N_CLIPS=1000] [--from]  (--from: one clip into every
other, N-1 pairs). Each step has a time-out (TIMEOUT_S) and reports when it did not finish.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
TIMEOUT_S = 900
FRAMES = 30


def make_library(folder: Path, n: int) -> None:
    text = (ROOT / "data_samples" / "walk.bvh").read_text()
    head, motion = text.split("Frames:", 1)
    lines = motion.splitlines()[2:2 + FRAMES]
    for i in range(n):
        rows = []
        for line in lines:
            values = line.split()
            values[0] = f"{float(values[0]) + 0.01 * i:.4f}"     # a different file per clip
            rows.append(" ".join(values))
        (folder / f"clip{i:04d}.bvh").write_text(
            f"{head}Frames: {FRAMES}\nFrame Time: 0.0333333\n" + "\n".join(rows) + "\n")


def timed(name: str, cmd: list[str], env: dict) -> float | None:
    t0 = time.perf_counter()
    try:
        done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=TIMEOUT_S, env=env)
    except subprocess.TimeoutExpired:
        print(f"{name:28s}: did not finish in {TIMEOUT_S} s")
        return None
    wall = time.perf_counter() - t0
    status = "" if done.returncode == 0 else f"  FAILED: {(done.stderr or done.stdout)[-300:]}"
    print(f"{name:28s}: {wall:7.1f} s{status}")
    return wall


def main() -> int:
    n = int(sys.argv[1]) if len(sys.argv) > 1 and sys.argv[1].isdigit() else 1000
    from_mode = "--from" in sys.argv
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}
    lsopa = str(BIN / "lsopa")
    with tempfile.TemporaryDirectory() as tmp:
        lib, pairs = Path(tmp) / "lib", Path(tmp) / "pairs.txt"
        lib.mkdir()
        make_library(lib, n)
        mode = ["--from", str(lib / "clip0000.bvh"), "--to", str(lib)] if from_mode else ["--all"]
        n_pairs = n - 1 if from_mode else n * (n - 1)
        print(f"library: {n} clips of {FRAMES} frames, {n_pairs:,} pairs")
        total = [timed("lsopa pairs", [lsopa, "pairs", str(lib), *mode, "-o", str(pairs)], env)]
        build = Path(tmp) / "build"
        make = ["make", "--no-print-directory", "-n", "batch", f"PAIRS={pairs}", f"BUILD={build}", f"OUT={tmp}/out",
                "VENV_STAMP=", f"LSOPA={lsopa}"]
        total.append(timed("make -n batch (plan)", make, env))
        timed("make -n batch (again)", make, env)
        snakemake = shutil.which("snakemake", path=str(BIN))
        if snakemake:
            workflow = [snakemake, "-s", str(ROOT / "workflow/Snakefile"), "-n", "--quiet", "--cores", "2", "--config",
                        f"pairs={pairs}", f"build={tmp}/sbuild", f"out={tmp}/sout", f"lsopa={lsopa}"]
            total.append(timed("snakemake -n (plan)", workflow, env))
            timed("snakemake -n (again)", workflow, env)
        if None not in total:
            print(f"{'total (the first three)':28s}: {sum(total):7.1f} s")
        print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
