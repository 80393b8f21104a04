"""Benchmark (not a test): `make -j2 batch` of 10 real CMU pairs, this checkout against a
baseline commit (default d36f193: a process per stage, and a fit for every method), in one run
so both see the same machine.

Each side runs its own Makefile and package from a fresh build folder, through an `lsopa`
wrapper that imports that side's package, with the default method (continuation, which needs
no fit) and with a latent method (linear: both sides fit, so what differs is the processes).
Prints pairs per minute for each and the ratio.
Needs ../shared/data/cmu and git; skips otherwise. BASELINE=<commit> picks another baseline.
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
CMU = ROOT.parent / "shared" / "data" / "cmu"
CLIPS = ["02/02_01.amc", "02/02_02.amc", "02/02_04.amc", "02/02_05.amc", "05/05_01.amc", "05/05_02.amc"]
N_PAIRS = 10
BASELINE = os.environ.get("BASELINE", "d36f193")


def wrapper(folder: Path, package_root: Path) -> Path:
    """An `lsopa` command running the package under package_root."""
    path = folder / "lsopa"
    path.write_text(f"#!/bin/sh\nPYTHONPATH={package_root} exec {sys.executable} -m lsopa_cli \"$@\"\n")
    path.chmod(0o755)
    return path


def batch(tree: Path, lsopa: Path, pairs: Path, config: Path, work: Path) -> float:
    """Wall seconds of `make -j2 batch` in source tree `tree`, from an empty build folder."""
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    cmd = ["make", "--no-print-directory", "-C", str(tree), "-j2", "batch", f"PAIRS={pairs}", f"BUILD={work}/build",
           f"OUT={work}/out", "VENV_STAMP=", f"LSOPA={lsopa}", f"CONFIG={config}"]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, env=env)
    return time.perf_counter() - t0


def main() -> int:
    if not (CMU / "README.md").is_file() or shutil.which("git") is None or shutil.which("make") is None:
        print("bench_batch: skipped (needs ../shared/data/cmu, git and make)")
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        base = tmp / "baseline"
        base.mkdir()
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", BASELINE], check=True, capture_output=True)
        subprocess.run(["tar", "-x", "-C", str(base)], input=archive.stdout, check=True)
        lib = tmp / "lib"
        lib.mkdir()
        for clip in CLIPS:
            (lib / Path(clip).name).symlink_to(CMU / clip)
        for asf in ("02/02.asf", "05/05.asf"):
            (lib / Path(asf).name).symlink_to(CMU / asf)
        here = wrapper(tmp, ROOT)
        subprocess.run([str(here), "pairs", str(lib), "--all", "-o", str(tmp / "all.txt")], check=True,
                       capture_output=True)
        lines = [line for line in (tmp / "all.txt").read_text().splitlines() if line and not line.startswith("#")]
        pairs = tmp / "pairs.txt"
        pairs.write_text("\n".join(lines[:N_PAIRS]) + "\n")
        (tmp / "b").mkdir()
        sides = {"baseline " + BASELINE: (base, wrapper(tmp / "b", base)), "this checkout": (ROOT, here)}
        # The default method (continuation: no fit is needed) and a latent method (linear: the fit
        # runs on both sides, so only the process count differs).
        configs = {"default": ROOT / "configs" / "default.yaml", "linear": tmp / "linear.yaml"}
        configs["linear"].write_text("solve:\n  method: linear\n")
        for name, config in configs.items():
            rates = {}
            for label, (tree, lsopa) in sides.items():
                wall = batch(tree, lsopa, pairs, config, tmp / f"{name}-{label.replace(' ', '_')}")
                rates[label] = 60 * N_PAIRS / wall
                print(f"make -j2 batch, {N_PAIRS} CMU pairs, method {name:8s} {label:24s}: {wall:6.1f} s = "
                      f"{rates[label]:5.1f} pairs/min")
            before, after = rates.values()
            print(f"make -j2 batch, method {name}: {after / before:.2f}x the baseline's pairs per minute")
    return 0


if __name__ == "__main__":
    sys.exit(main())
