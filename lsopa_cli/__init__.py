"""lsopa: transition motion between two motion-capture clips (GPDM + LSOPA, Li et al. 2019)."""

import os

__version__ = "0.1.0"

# One BLAS thread, always, so that a result never depends on the machine's thread settings: a
# threaded BLAS sums in another order, the rounding differs, and an optimiser's path (hence the
# output's bytes) moves with it. The matrices are small (a few hundred rows), so threads only
# add stalls there and oversubscribe `make -j`. Applies when lsopa is imported before numpy (the
# `lsopa` command). LSOPA_BLAS_THREADS=N lifts the pin (benchmarks); the same-bytes promise then
# holds only for one N.
_threads = os.environ.get("LSOPA_BLAS_THREADS", "1")
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = _threads
