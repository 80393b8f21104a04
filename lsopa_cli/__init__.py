"""lsopa: transition motion between two motion-capture clips (GPDM + LSOPA, Li et al. 2019)."""

import os

__version__ = "0.1.0"

# The model's matrices are small (a few hundred rows): multi-threaded BLAS only adds stalls there,
# and oversubscribes the machine when make -j runs several stages at once. Applies when lsopa is
# imported before numpy (the `lsopa` command); a user's own setting wins.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
