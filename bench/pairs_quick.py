"""Run part of a pairs suite: some of its pairs at some N', for iterating on one failing case.

    python bench/pairs_quick.py configs/suites/pairs.yaml -o /tmp/quick \
        --pairs walk-dance,kick-jump --frames 15,60 [--methods continuation] [--config my.yaml]

Writes what `lsopa evaluate --suite` writes (cases/, summary.json, summary.md) for the subset
only, and prints the summary table. Pair names are the suite's `name` keys; an unknown one is an
error (the list of names is printed). Not a benchmark: this is here next to the timings because
it is a developer's tool, not part of the product.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from lsopa_cli.config import load_config  # noqa: E402
from lsopa_cli.evaluation.pairs import load_pairs, run_pairs  # noqa: E402


def _list(text):
    return [t.strip() for t in text.split(",") if t.strip()] if text else None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("suite")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--pairs", help="comma-separated pair names (default: all)")
    ap.add_argument("--frames", help="comma-separated N' values (default: each pair's own)")
    ap.add_argument("--methods", help="comma-separated methods (default: the suite's)")
    ap.add_argument("--config", default=None, help="config YAML (default: the built-in one)")
    args = ap.parse_args(argv)

    suite = load_pairs(args.suite)
    names = _list(args.pairs)
    if names:
        known = {p.name for p in suite["pairs"]}
        unknown = [n for n in names if n not in known]
        if unknown:
            print(f"pairs_quick: unknown pair {unknown[0]!r}; the suite has: {', '.join(sorted(known))}",
                  file=sys.stderr)
            return 2
        suite["pairs"] = [p for p in suite["pairs"] if p.name in names]
    frames = _list(args.frames)
    if frames:
        wanted = tuple(int(f) for f in frames)
        suite["pairs"] = [replace(p, frames=wanted) for p in suite["pairs"]]
    if args.methods:
        suite["methods"] = tuple(_list(args.methods))
    start = time.perf_counter()
    run_pairs(suite, load_config(args.config), args.output)
    print((Path(args.output) / "summary.md").read_text())
    print(f"{sum(len(p.frames) for p in suite['pairs'])} transitions x {len(suite['methods'])} methods "
          f"in {time.perf_counter() - start:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
