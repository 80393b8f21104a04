# Long contexts: the 15-frame gaps of configs/suites/cmu.yaml whose take leaves a full 5 s
# (150 model frames) of context on both sides, so every GPDM is fitted on N = 300 frames and
# refitted on 315. For the sparse fit against the exact one (docs/method.md, "Long contexts"):
#   lsopa evaluate --suite configs/suites/cmu-long.yaml -o out/long-exact
#   lsopa evaluate --suite configs/suites/cmu-long.yaml --config configs/sparse.yaml -o out/long-sparse
# Only the lsopa method: the pose methods use no model, so the fit does not change them.
data_root: ../../../shared/data/cmu
context: 5.0
methods: [lsopa]
cases:
  - {name: 13_29-Twist-ArmCircle-15, take: 13/13_29.amc, gap: "296:15"}   # change at model frame 303
  - {name: 13_29-ArmCircle-ToeTouch1-15, take: 13/13_29.amc, gap: "473:15"}   # change at model frame 480
  - {name: 13_29-ToeTouch1-KneeRaise-15, take: 13/13_29.amc, gap: "668:15"}   # change at model frame 675
  - {name: 13_29-KneeRaise-Squat-15, take: 13/13_29.amc, gap: "944:15"}   # change at model frame 951
  - {name: 13_30-Twist-KneeRaise-15, take: 13/13_30.amc, gap: "194:15"}   # change at model frame 201
  - {name: 13_30-KneeRaise-Squat-15, take: 13/13_30.amc, gap: "347:15"}   # change at model frame 354
  - {name: 13_31-KneeRaise-ToeTouch1-15, take: 13/13_31.amc, gap: "239:15"}   # change at model frame 246
  - {name: 13_31-ToeTouch1-Twist-15, take: 13/13_31.amc, gap: "341:15"}   # change at model frame 348
  - {name: 13_31-Twist-Jog-15, take: 13/13_31.amc, gap: "395:15"}   # change at model frame 402
  - {name: 13_31-Jog-ArmCircle-15, take: 13/13_31.amc, gap: "506:15"}   # change at model frame 513
  - {name: 02_05-mid-15, take: 02/02_05.amc, gap: "224:15"}   # take: 463 model frames
  - {name: 02_06-mid-15, take: 02/02_06.amc, gap: "271:15"}   # take: 558 model frames
