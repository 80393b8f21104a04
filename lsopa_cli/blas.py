"""One BLAS thread, so that a result never depends on the machine's thread settings.

A threaded BLAS sums in another order, the rounding differs, and an optimiser's path (hence the
output's bytes) moves with it. The matrices here are small (a few hundred rows), so threads only
add stalls and oversubscribe `make -j`. BLAS reads its thread count once, when numpy (or scipy)
is first imported, so :func:`pin_threads` must run before that: the `lsopa` command does it
first thing (lsopa_cli/cli.py), and so does the test suite (tests/conftest.py). A program that
uses lsopa_cli as a library and wants the command's bytes calls it before importing numpy.
"""

from __future__ import annotations

import os
import sys

THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
LIFT = "LSOPA_BLAS_THREADS"   # =N runs BLAS on N threads (benchmarks); same bytes then only for one N


def pin_threads(environ=None) -> bool:
    """Set every BLAS thread variable to 1 (or to ``LSOPA_BLAS_THREADS``) in `environ` (default
    ``os.environ``). True if it takes effect: numpy not imported yet in this process."""
    environ = os.environ if environ is None else environ
    threads = environ.get(LIFT, "1")
    for name in THREAD_VARIABLES:
        environ[name] = threads
    return "numpy" not in sys.modules
