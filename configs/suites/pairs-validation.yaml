# The validation pairs suite (`lsopa evaluate --suite configs/suites/pairs-validation.yaml`): the
# same measures and limits as pairs.yaml, on takes no constant was chosen on. Every pair blends
# one take marked "validation" in the data's README (playground 01_02..01_14, uneven terrain
# 03_01..03_04, the four DAZ files in daz/) with one of the older takes, in either order, within
# one skeleton family (ASF with ASF, any CMU subject; DAZ with DAZ). Each at every N' of `frames`
# (model frames at 30 fps: 0.5, 1, 2 and 4 s), measured from the written BVH against A's last and
# B's first `window` seconds. daz/salsa_10.bvh is a 60 fps take whose header says 120: fps 60.
# This suite is for reporting, never for tuning: choose constants on pairs.yaml, then run this.
data_root: ../../../shared/data/cmu
window: 2.0
frames: [15, 30, 60, 120]
methods: [continuation, hermite]
pairs:
  - {name: val-climb-walk, a: 01/01_02.amc, b: 02/02_01.amc}
  - {name: val-walk-under, a: 05/05_01.amc, b: 01/01_05.amc}
  - {name: val-hang-exercise, a: 01/01_09.amc, b: 13/13_29.amc}
  - {name: val-dance-swing, a: 05/05_03.amc, b: 01/01_11.amc}
  - {name: val-jumpdown-punch, a: 01/01_14.amc, b: 02/02_05.amc}
  - {name: val-terrain-dance, a: 03/03_01.amc, b: 05/05_02.amc}
  - {name: val-jump-terrain, a: 02/02_04.amc, b: 03/03_02.amc}
  - {name: val-terrain-salsa, a: 03/03_03.amc, b: 60/60_12.amc, fps_b: 60}
  - {name: val-kick-terrain, a: 11/11_01.amc, b: 03/03_04.amc}
  - {name: val-daz-martial-kick, a: daz/martial_04.bvh, b: 10/10_01.bvh}
  - {name: val-daz-dance-martial, a: 94/94_04.bvh, b: daz/martial_07.bvh}
  - {name: val-daz-indian-salsa, a: daz/indian_07.bvh, b: 60/60_12.bvh, fps_b: 60}
  - {name: val-daz-salsa-kick, a: daz/salsa_10.bvh, b: 11/11_01.bvh, fps_a: 60}
  - {name: val-daz-kick-salsa, a: 10/10_01.bvh, b: daz/salsa_10.bvh, fps_b: 60}
