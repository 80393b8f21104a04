# lsopa: set-up, demo, tests, benchmarks and batch blending.
#   make demo    create .venv, install lsopa, blend the shipped samples
#   make test    create .venv, install lsopa, run the whole test suite
#   make lint    ruff check (the rules are in pyproject.toml)
#   make docs    regenerate docs/cli.md and docs/config.md (a test fails when they are stale)
#   make batch PAIRS=pairs.txt [CONFIG=...] [-j4]   blend every pair through stage artifacts
#   make samples regenerate data_samples/ ; make bench  print timings

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
LSOPA ?= $(BIN)/lsopa
# The set-up stamp; the batch test passes VENV_STAMP= so it never reinstalls.
VENV_STAMP ?= $(VENV)/.installed
CONFIG ?= configs/default.yaml
PAIRS ?= data_samples/pairs.txt
BUILD ?= build
OUT ?= out

.PHONY: demo test lint docs bench samples clean venv batch evaluate evaluate-pairs figures update-reference
.DEFAULT_GOAL := demo

# constraints.txt: the exact versions the tests passed with, so a fresh clone gets them too.
$(VENV)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -c constraints.txt -e '.[plot,test,workflow,dev]'
	touch $@

venv: $(VENV)/.installed

demo: $(VENV)/.installed
	@mkdir -p $(OUT)
	$(LSOPA) blend data_samples/walk.bvh data_samples/swing.bvh -o $(OUT)/walk_to_swing.bvh
	@echo "demo output: $(OUT)/walk_to_swing.bvh (walk, transition, swing; open it in any BVH player)"

test: $(VENV)/.installed
	$(BIN)/python -m pytest -q -n 2

lint: $(VENV)/.installed
	$(BIN)/ruff check .

docs: $(VENV)/.installed
	$(BIN)/python -m lsopa_cli.docgen

# bench_speed: start-up, I/O, the objective and blends, before (BEFORE_REV) and after, in one run;
# bench_library: the 56-pair library run, make and Snakemake, against d36f193's make.
bench: $(VENV)/.installed
	$(BIN)/python bench/bench_speed.py
	$(BIN)/python bench/bench_fit.py
	$(BIN)/python bench/bench_library.py --before d36f193
	$(BIN)/python bench/bench_batch.py

samples: $(VENV)/.installed
	$(BIN)/python -m lsopa_cli.samples data_samples

# The paper's error test on real CMU takes (needs ../shared/data/cmu): summary.md, summary.json.
evaluate: $(VENV)/.installed
	$(LSOPA) evaluate --suite configs/suites/cmu.yaml -o $(OUT)/evaluate
	@echo "suite results: $(OUT)/evaluate/summary.md"

# Blends of unrelated takes at N' 15..120, judged against the clips' own motion (no ground truth).
evaluate-pairs: $(VENV)/.installed
	$(LSOPA) evaluate --suite configs/suites/pairs.yaml -o $(OUT)/evaluate-pairs
	@echo "pairs results: $(OUT)/evaluate-pairs/summary.md"

# The figures of the README and docs/results.md: one evaluated case, the paper-style pairs
# compared by eye, and three blends previewed around the transition span blend prints.
CMU ?= ../shared/data/cmu
PREVIEWS := 02/02_01.amc:05/05_02.amc 13/13_29.amc:02/02_02.amc 94/94_04.bvh:10/10_01.bvh
figures: $(VENV)/.installed
	$(LSOPA) evaluate $(CMU)/13/13_29.amc --gap 296:15 -o docs/figures/13_29-twist-armcircle
	$(LSOPA) plot $(CMU)/05/05_01.amc $(CMU)/05/05_02.amc -o docs/figures/walk-to-dance
	$(LSOPA) plot $(CMU)/02/02_01.amc $(CMU)/11/11_01.amc -o docs/figures/walk-to-kick
	@mkdir -p $(OUT)/previews
	@for pair in $(PREVIEWS); do \
	  a=$${pair%%:*}; b=$${pair##*:}; name=$$(basename $${a%.*})-to-$$(basename $${b%.*}); \
	  $(LSOPA) blend $(CMU)/$$a $(CMU)/$$b -o $(OUT)/previews/$$name.bvh --quiet 2> $(OUT)/previews/$$name.log || exit 1; \
	  span=$$(sed -n 's/.*transition frames \([0-9]*:[0-9]*\).*/\1/p' $(OUT)/previews/$$name.log); \
	  $(LSOPA) preview $(OUT)/previews/$$name.bvh -o docs/figures/preview-$$name.png --transition $$span || exit 1; \
	done

# Rewrite the CI regression reference (tests/reference/ci_suite.json) and show what changed.
# Commit the result deliberately, with the reason in the message.
update-reference: $(VENV)/.installed
	$(BIN)/python -m lsopa_cli.evaluation.regression --update
	$(BIN)/python tests/test_sample_blends.py --update

clean:
	rm -rf $(BUILD) $(OUT)

# Batch blending: the rules for every pair are generated from PAIRS (see lsopa_cli/batch.py).
ifneq ($(filter batch,$(MAKECMDGOALS)),)
include $(BUILD)/batch.mk
endif

# Regenerated on every run (PAIRS, CONFIG or the paths may have changed), but replaced only when
# its content changes, so make does not restart for nothing. The temp name holds the shell's PID
# ($$$$), so two `make batch` in one build folder never write the same one.
$(BUILD)/batch.mk: $(PAIRS) $(VENV_STAMP) FORCE
	@mkdir -p $(BUILD)
	@$(LSOPA) batch-rules $(PAIRS) --config $(CONFIG) --build $(BUILD) --out $(OUT)/batch --lsopa $(LSOPA) \
	  > $@.$$$$.tmp || { rm -f $@.$$$$.tmp; exit 1; }; \
	  if cmp -s $@.$$$$.tmp $@; then rm $@.$$$$.tmp; else mv $@.$$$$.tmp $@; fi

.PHONY: FORCE
FORCE:
