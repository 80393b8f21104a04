"""A library run: all ordered pairs of 8 real CMU clips (56 blends) on this machine, with
Snakemake (--cores 2) and with make batch -j2, from empty build folders each time.

Prints pairs per minute for each, the engines' overhead per job (wall time x cores minus the
stages' own summed wall times, over the number of jobs: the ingests, one `lsopa part` per part
of the batch (lsopa_cli.batch.part_count) and the table), and the projection to 1,000 clips.
Needs ../shared/data/cmu and snakemake (pip install '.[workflow]'); skips otherwise.

    python bench/bench_library.py [--before REV]

--before REV: also `make -j2 batch` of the same pairs with the lsopa of commit REV (its files
from `git archive`, its Makefile and package), in the same run, and the speed-up over it.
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
CLIPS = ["02/02_01.amc", "02/02_02.amc", "02/02_04.amc", "02/02_05.amc", "02/02_06.amc",
         "05/05_01.amc", "05/05_02.amc", "05/05_04.amc"]
BIN = Path(sys.executable).parent


def stage_seconds(folder: Path) -> float:
    """The summed wall times the stage commands wrote (--time-file) under `folder`."""
    return sum(float(p.read_text()) for p in folder.rglob("*.time"))


def make_batch(root: Path, pairs: Path, build: Path, out: Path) -> float:
    """Wall seconds of `make -j2 batch` of `pairs` with the Makefile and package under `root`."""
    env = {**os.environ, "PYTHONPATH": str(root)}
    t0 = time.perf_counter()
    subprocess.run(["make", "--no-print-directory", "-j2", "batch", f"PAIRS={pairs}", f"BUILD={build}",
                    f"OUT={out}", "VENV_STAMP=", f"LSOPA={BIN / 'lsopa'}"], cwd=root, check=True,
                   capture_output=True, env=env)
    return time.perf_counter() - t0


def main() -> int:
    before = sys.argv[sys.argv.index("--before") + 1] if "--before" in sys.argv else None
    snakemake = shutil.which("snakemake", path=str(BIN))
    if not (CMU / "README.md").is_file() or snakemake is None:
        print("bench_library: skipped (needs ../shared/data/cmu and snakemake)")
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        lib = Path(tmp) / "lib"
        lib.mkdir()
        for clip in CLIPS:
            (lib / Path(clip).name).symlink_to(CMU / clip)
        for asf in ("02/02.asf", "05/05.asf"):
            (lib / Path(asf).name).symlink_to(CMU / asf)
        pairs = Path(tmp) / "pairs.txt"
        subprocess.run([str(BIN / "lsopa"), "pairs", str(lib), "--all", "-o", str(pairs)], check=True,
                       capture_output=True)
        n_pairs = sum(1 for line in pairs.read_text().splitlines() if line and not line.startswith("#"))
        sys.path.insert(0, str(ROOT))
        from lsopa_cli.batch import part_count
        n_jobs = len(CLIPS) + part_count(n_pairs) + 1
        results = {}
        if before:
            old = Path(tmp) / "before"
            old.mkdir()
            archive = subprocess.run(["git", "-C", str(ROOT), "archive", before], check=True, capture_output=True)
            subprocess.run(["tar", "-x", "-C", str(old)], input=archive.stdout, check=True)
            wall = make_batch(old, pairs, Path(tmp) / "before-build", Path(tmp) / "before-out")
            results["before"] = wall
            print(f"make at {before}: {n_pairs} pairs in {wall:6.1f} s = {60 * n_pairs / wall:5.1f} pairs/min")
        for engine in ("snakemake", "make"):
            build, out = Path(tmp) / engine / "build", Path(tmp) / engine / "out"
            if engine == "snakemake":
                cmd = [snakemake, "-s", str(ROOT / "workflow/Snakefile"), "--cores", "2", "--quiet", "--config",
                       f"pairs={pairs}", f"build={build}", f"out={out}", f"lsopa={BIN / 'lsopa'}"]
                t0 = time.perf_counter()
                subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True,
                               env={**os.environ, "PYTHONPATH": str(ROOT)})
                wall = time.perf_counter() - t0
            else:
                wall = make_batch(ROOT, pairs, build, out.parent)
            stages = stage_seconds(out.parent)          # build and outputs both lie under it
            results[engine] = (wall, stages)
            print(f"{engine:9s}: {n_pairs} pairs in {wall:6.1f} s = {60 * n_pairs / wall:5.1f} pairs/min; "
                  f"stages {stages:6.1f} s; overhead {(2 * wall - stages) / n_jobs:5.2f} s per job "
                  f"({n_jobs} jobs, 2 cores)")
        if before:
            print(f"make: {results['before'] / results['make'][0]:.2f}x the pairs per minute of {before}")
        print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the end")
        wall, stages = results["snakemake"]
        per_pair = 2 * wall / n_pairs          # CPU-s a pair, all costs in (2 cores busy throughout)
        hours = 999000 * per_pair / 3600
        print(f"projection: 1,000 clips = 999,000 ordered pairs x {per_pair:.1f} CPU-s a pair (Snakemake, "
              f"measured above) = {hours:,.0f} CPU-hours: {hours / 2:,.0f} h on these 2 cores, "
              f"{hours / 200:,.1f} h on 200 cluster cores; the stages alone take {stages / n_pairs:.1f} CPU-s a pair")
    return 0


if __name__ == "__main__":
    sys.exit(main())
