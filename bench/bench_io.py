"""Benchmark (not a test): the readers against a one-pass numpy parse of the same numbers, and
the BVH writer against the earlier regular-expression writer (kept here only, to compare).

    python bench/bench_io.py [--repeats R] [--root CHECKOUT]

--root reads with another checkout's lsopa_cli (make bench passes the commit before this work).

Times are CPU seconds of this process (time.process_time), minimum of R runs: the machine is
shared, and CPU time is what another process's load disturbs least. The "numpy" figure is
np.fromstring over the file's numbers alone (extracted beforehand, not timed): the least any
text reader can do. "parse" is the reader's text stage alone (values checked, no rotations);
"reader" the whole read into a Motion (Euler angles to matrices included).
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CMU = ROOT.parent / "shared" / "data" / "cmu"
if "--root" in sys.argv:
    sys.path.insert(0, sys.argv[sys.argv.index("--root") + 1])
else:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from lsopa_cli.formats import asfamc, bvh  # noqa: E402

AMC_TAKES = ["03/03_04.amc", "02/02_05.amc", "05/05_01.amc"]   # 4653, 1854, 598 frames
BVH_TAKES = ["11/11_01.bvh", "10/10_01.bvh", "01/01_01.bvh"]
SAMPLES = [ROOT / "data_samples" / "walk.bvh", ROOT / "data_samples" / "walk.amc"]


def best(f, repeats: int) -> float:
    """Minimum CPU ms of f() over repeats."""
    times = []
    for _ in range(repeats):
        t0 = time.process_time()
        f()
        times.append(time.process_time() - t0)
    return 1e3 * min(times)


def amc_numbers(path: Path) -> str:
    lines = path.read_text().splitlines()
    out = []
    for raw in lines:
        tok = raw.split()
        if tok and raw[0] not in "#:" and not raw.strip().isdigit():
            out.append(" ".join(tok[1:]))
    return "\n".join(out)


def bvh_numbers(path: Path) -> str:
    text = path.read_text()
    return text[text.index("Frame Time"):].split("\n", 1)[1]


# --- the writer as it was at d36f193 (three regular-expression passes), for comparison only
_TRAILING = re.compile(r"(\.\d*?)0+(?=[ \n])")
_BARE_POINT = re.compile(r"\.(?=[ \n])")
_MINUS_ZERO = re.compile(r"(?<![\w.])-0(?=[ \n])")


def old_rows(values: np.ndarray, precision: int = 6) -> str:
    row = " ".join([f"%.{precision}f"] * values.shape[1]) + "\n"
    text = "".join(row % tuple(r) for r in values.tolist())
    return _MINUS_ZERO.sub("0", _BARE_POINT.sub("", _TRAILING.sub(r"\1", text)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--root", help="a checkout whose lsopa_cli to time")
    args = ap.parse_args()
    R = args.repeats
    print(f"I/O of {Path(bvh.__file__).parents[2]}, CPU ms (min of {R})")
    print("numpy = np.fromstring over the same numbers (split = np.array(text.split(), float)); x = / numpy")
    print(f"{'file':16s} {'frames':>7s} {'numpy':>7s} {'split':>7s} {'parse':>7s} {'x':>5s} {'reader':>7s} {'x':>5s}")
    for rel in AMC_TAKES:
        path = CMU / rel
        if not path.exists():
            print(f"{rel:16s} skipped (no CMU data)")
            continue
        nums = amc_numbers(path)
        asf = asfamc.parse_asf(asfamc.default_asf_path(path))
        m = asfamc.load_asfamc(path)
        t_np = best(lambda: np.fromstring(nums, sep=" "), R)
        t_split = best(lambda: np.array(nums.split(), dtype=np.float64), R)
        t_parse = best(lambda: asfamc._parse_amc(path, asf), R)
        t_read = best(lambda: asfamc.load_asfamc(path), R)
        print(f"{rel:16s} {m.n_frames:7d} {t_np:7.1f} {t_split:7.1f} {t_parse:7.1f} {t_parse / t_np:5.2f} "
              f"{t_read:7.1f} {t_read / t_np:5.2f}")
    for rel in BVH_TAKES:
        path = CMU / rel
        if not path.exists():
            print(f"{rel:16s} skipped (no CMU data)")
            continue
        nums = bvh_numbers(path)
        m = bvh.read_bvh(path)

        def parse():
            text, _ = bvh.read_text(path, "BVH file")
            lines = text.splitlines()
            bvh._motion_values(lines, bvh._validate(lines, str(path)), str(path))
        t_np = best(lambda: np.fromstring(nums, sep=" "), R)
        t_split = best(lambda: np.array(nums.split(), dtype=np.float64), R)
        t_parse = best(parse, R)
        t_read = best(lambda: bvh.read_bvh(path), R)
        print(f"{rel:16s} {m.n_frames:7d} {t_np:7.1f} {t_split:7.1f} {t_parse:7.1f} {t_parse / t_np:5.2f} "
              f"{t_read:7.1f} {t_read / t_np:5.2f}")

    if not hasattr(bvh, "_format_rows"):
        return      # a checkout before the direct writer: nothing more to compare
    print(f"\nBVH writer, CPU ms (min of {R}): the motion block's text, earlier regex passes vs direct")
    print(f"{'file':34s} {'values':>8s} {'before':>7s} {'after':>7s} {'speed-up':>8s} {'same':>5s}")
    for rel in BVH_TAKES[:2] + AMC_TAKES[:1]:
        path = CMU / rel
        if not path.exists():
            continue
        m = bvh.read_bvh(path) if rel.endswith(".bvh") else asfamc.load_asfamc(path)
        v = bvh.channels_from_motion(m.skeleton, m.rotations, m.root_positions)
        same = old_rows(v) == bvh._format_rows(v, 6)
        t_old = best(lambda: old_rows(v), R)
        t_new = best(lambda: bvh._format_rows(v, 6), R)
        print(f"{rel:34s} {v.size:8d} {t_old:7.1f} {t_new:7.1f} {t_old / t_new:7.2f}x {str(same):>5s}")
        t_ch = best(lambda: bvh.channels_from_motion(m.skeleton, m.rotations, m.root_positions), R)
        print(f"{'  channels_from_motion':34s} {'':8s} {'':7s} {t_ch:7.1f}")
    with tempfile.TemporaryDirectory() as tmp:
        m = bvh.read_bvh(SAMPLES[0])
        t = best(lambda: bvh.write_bvh(Path(tmp) / "w.bvh", m.skeleton, m.channel_values, m.fps), R)
        print(f"{'write_bvh data_samples/walk.bvh':34s} {m.channel_values.size:8d} {'':7s} {t:7.1f}")


if __name__ == "__main__":
    main()
