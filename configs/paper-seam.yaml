# The decode closest to the paper: the transition's poses are f(x'_i) with only the position
# misses at A's end and B's start blended out (no matching of the clips' speed at the seams).
# `lsopa evaluate --suite configs/suites/cmu.yaml --config configs/paper-seam.yaml -o DIR`
export:
  seam: linear
