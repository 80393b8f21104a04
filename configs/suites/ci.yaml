# The CI regression subset of configs/suites/cmu.yaml (a few cases, well under 3 minutes).
# tests/test_regression.py runs it and compares with tests/reference/ci_suite.json;
# `make update-reference` rewrites that file (a deliberate, reviewed commit).
data_root: ../../../shared/data/cmu
context: 2.0
cases:
  - {name: 13_29-Twist-ArmCircle-15, take: 13/13_29.amc, gap: "296:15"}
  - {name: 05_02-mid-15, take: 05/05_02.amc, gap: "132:15"}
  - {name: 131_01-mid-15, take: 131/131_01.bvh, gap: "116:15"}
  - {name: 05_01-mid-30, take: 05/05_01.amc, gap: "59:30"}
