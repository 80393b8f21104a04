# The no-truth suite (`make evaluate-pairs`, `lsopa evaluate --suite configs/suites/pairs.yaml`):
# blends of unrelated takes, each at every N' of `frames` (model frames at 30 fps: 0.5, 1, 2 and
# 4 s), measured from the written BVH against A's last and B's first `window` seconds.
# Both file kinds (ASF/AMC, BVH) and three skeleton families (CMU ASF, DAZ, 3dsMax BVH); pairs of
# different subjects (bone lengths differ) and one 60 fps take, whose BVH header says 120 fps.
data_root: ../../../shared/data/cmu
window: 2.0
frames: [15, 30, 60, 120]
methods: [continuation, hermite]   # add lsopa for the paper's method (slow at N' 120: ~12 s a blend)
pairs:
  - {name: walk-exercise, a: 02/02_01.amc, b: 13/13_29.amc}
  - {name: walk-dance, a: 02/02_01.amc, b: 05/05_02.amc}
  - {name: exercise-dance, a: 13/13_29.amc, b: 05/05_03.amc}
  - {name: scoop-punch, a: 02/02_06.amc, b: 02/02_05.amc}
  - {name: walk-punch, a: 05/05_01.amc, b: 02/02_05.amc}
  - {name: kick-jump, a: 11/11_01.amc, b: 02/02_04.amc}
  - {name: salsa-exercise, a: 60/60_12.amc, b: 13/13_30.amc, fps_a: 60}
  - {name: playground-dance, a: 01/01_01.amc, b: 05/05_04.amc}
  - {name: exercise-walk, a: 13/13_31.amc, b: 02/02_02.amc}
  - {name: daz-kick-kick, a: 11/11_01.bvh, b: 10/10_01.bvh}
  - {name: daz-dance-kick, a: 94/94_04.bvh, b: 10/10_01.bvh}
  - {name: daz-kick-salsa, a: 10/10_01.bvh, b: 60/60_12.bvh, fps_b: 60}
  - {name: daz-dance-kick2, a: 94/94_04.bvh, b: 11/11_01.bvh}
  - {name: max-walk-hop, a: 131/131_01.bvh, b: 131/131_03.bvh}
