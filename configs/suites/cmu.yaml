# The gap-filling suite on real CMU takes (`make evaluate`, `lsopa evaluate --suite`).
# Every case cuts `gap` = START:LENGTH frames at the 30 fps model rate out of a continuous take;
# the methods fill it from the 60 frames (2 s) of context each side (less where the take is
# shorter) and are scored against the frames that were cut.
#  - 13_29, 13_30, 13_31: gaps centred on real activity changes. The mocap6 label files
#    (../shared/data/cmu/labels) give one label per 12 AMC frames; a change at label k is at
#    model frame 3k (noted per case: from -> to).
#  - 02_01..02_06, 05_01..05_06: gaps in the middle of each take.
#  - 131_01 (start-walk-stop), 131_03 (start-hop-stop): gaps in the middle.
data_root: ../../../shared/data/cmu
context: 2.0
cases:
  - {name: 13_29-JumpJack-Twist-15, take: 13/13_29.amc, gap: "110:15"}   # change at model frame 117
  - {name: 13_29-JumpJack-Twist-30, take: 13/13_29.amc, gap: "102:30"}   # change at model frame 117
  - {name: 13_29-Twist-ArmCircle-15, take: 13/13_29.amc, gap: "296:15"}   # change at model frame 303
  - {name: 13_29-Twist-ArmCircle-30, take: 13/13_29.amc, gap: "288:30"}   # change at model frame 303
  - {name: 13_29-ArmCircle-ToeTouch1-15, take: 13/13_29.amc, gap: "473:15"}   # change at model frame 480
  - {name: 13_29-ArmCircle-ToeTouch1-30, take: 13/13_29.amc, gap: "465:30"}   # change at model frame 480
  - {name: 13_29-ToeTouch1-KneeRaise-15, take: 13/13_29.amc, gap: "668:15"}   # change at model frame 675
  - {name: 13_29-ToeTouch1-KneeRaise-30, take: 13/13_29.amc, gap: "660:30"}   # change at model frame 675
  - {name: 13_29-KneeRaise-Squat-15, take: 13/13_29.amc, gap: "944:15"}   # change at model frame 951
  - {name: 13_29-KneeRaise-Squat-30, take: 13/13_29.amc, gap: "936:30"}   # change at model frame 951
  - {name: 13_30-Twist-KneeRaise-15, take: 13/13_30.amc, gap: "194:15"}   # change at model frame 201
  - {name: 13_30-Twist-KneeRaise-30, take: 13/13_30.amc, gap: "186:30"}   # change at model frame 201
  - {name: 13_30-KneeRaise-Squat-15, take: 13/13_30.amc, gap: "347:15"}   # change at model frame 354
  - {name: 13_30-KneeRaise-Squat-30, take: 13/13_30.amc, gap: "339:30"}   # change at model frame 354
  - {name: 13_30-Squat-Jog-15, take: 13/13_30.amc, gap: "476:15"}   # change at model frame 483
  - {name: 13_30-Squat-Jog-30, take: 13/13_30.amc, gap: "468:30"}   # change at model frame 483
  - {name: 13_31-Twist-KneeRaise-15, take: 13/13_31.amc, gap: "92:15"}   # change at model frame 99
  - {name: 13_31-Twist-KneeRaise-30, take: 13/13_31.amc, gap: "84:30"}   # change at model frame 99
  - {name: 13_31-KneeRaise-ToeTouch1-15, take: 13/13_31.amc, gap: "239:15"}   # change at model frame 246
  - {name: 13_31-KneeRaise-ToeTouch1-30, take: 13/13_31.amc, gap: "231:30"}   # change at model frame 246
  - {name: 13_31-ToeTouch1-Twist-15, take: 13/13_31.amc, gap: "341:15"}   # change at model frame 348
  - {name: 13_31-ToeTouch1-Twist-30, take: 13/13_31.amc, gap: "333:30"}   # change at model frame 348
  - {name: 13_31-Twist-Jog-15, take: 13/13_31.amc, gap: "395:15"}   # change at model frame 402
  - {name: 13_31-Twist-Jog-30, take: 13/13_31.amc, gap: "387:30"}   # change at model frame 402
  - {name: 13_31-Jog-ArmCircle-15, take: 13/13_31.amc, gap: "506:15"}   # change at model frame 513
  - {name: 13_31-Jog-ArmCircle-30, take: 13/13_31.amc, gap: "498:30"}   # change at model frame 513
  - {name: 13_31-ArmCircle-JumpJack-15, take: 13/13_31.amc, gap: "674:15"}   # change at model frame 681
  - {name: 02_01-mid-15, take: 02/02_01.amc, gap: "35:15"}   # take: 85 model frames
  - {name: 02_02-mid-15, take: 02/02_02.amc, gap: "29:15"}   # take: 74 model frames
  - {name: 02_03-mid-15, take: 02/02_03.amc, gap: "14:15"}   # take: 43 model frames
  - {name: 02_04-mid-15, take: 02/02_04.amc, gap: "52:15"}   # take: 120 model frames
  - {name: 02_04-mid-30, take: 02/02_04.amc, gap: "45:30"}   # take: 120 model frames
  - {name: 02_05-mid-15, take: 02/02_05.amc, gap: "224:15"}   # take: 463 model frames
  - {name: 02_05-mid-30, take: 02/02_05.amc, gap: "216:30"}   # take: 463 model frames
  - {name: 02_06-mid-15, take: 02/02_06.amc, gap: "271:15"}   # take: 558 model frames
  - {name: 02_06-mid-30, take: 02/02_06.amc, gap: "264:30"}   # take: 558 model frames
  - {name: 05_01-mid-15, take: 05/05_01.amc, gap: "67:15"}   # take: 149 model frames
  - {name: 05_01-mid-30, take: 05/05_01.amc, gap: "59:30"}   # take: 149 model frames
  - {name: 05_02-mid-15, take: 05/05_02.amc, gap: "132:15"}   # take: 280 model frames
  - {name: 05_02-mid-30, take: 05/05_02.amc, gap: "125:30"}   # take: 280 model frames
  - {name: 05_03-mid-15, take: 05/05_03.amc, gap: "46:15"}   # take: 108 model frames
  - {name: 05_04-mid-15, take: 05/05_04.amc, gap: "142:15"}   # take: 299 model frames
  - {name: 05_04-mid-30, take: 05/05_04.amc, gap: "134:30"}   # take: 299 model frames
  - {name: 05_05-mid-15, take: 05/05_05.amc, gap: "106:15"}   # take: 228 model frames
  - {name: 05_06-mid-15, take: 05/05_06.amc, gap: "103:15"}   # take: 221 model frames
  - {name: 131_01-mid-15, take: 131/131_01.bvh, gap: "116:15"}   # take: 248 model frames
  - {name: 131_01-mid-30, take: 131/131_01.bvh, gap: "109:30"}   # take: 248 model frames
  - {name: 131_03-mid-15, take: 131/131_03.bvh, gap: "130:15"}   # take: 275 model frames
  - {name: 131_03-mid-30, take: 131/131_03.bvh, gap: "122:30"}   # take: 275 model frames
