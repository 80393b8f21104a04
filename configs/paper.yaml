# The paper's setting in one flag: `lsopa blend A B --config configs/paper.yaml`.
# - the LSOPA method (constraints 19-21 on the GPDM latent path);
# - plain MAP over the kernel hyperparameters too (fit.kernels: map), with the iteration caps an
#   earlier release used (the fit does not converge; it stops at the cap);
# - the transition decoded as f(x'_i) with only the position misses at the seams blended out.
fit:
  kernels: map
  max_iter: 300
  gtol: 1.0e-4
solve:
  method: lsopa
refit:
  max_iter: 100
export:
  seam: linear
