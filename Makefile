# lsopa: set-up, demo, tests, benchmarks and batch blending.
#   make demo    create .venv, install lsopa, blend the shipped samples
#   make test    create .venv, install lsopa, run the whole test suite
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

.PHONY: demo test bench samples clean venv batch
.DEFAULT_GOAL := demo

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[plot,test]'
	touch $@

venv: $(VENV)/.installed

demo: $(VENV)/.installed
	@mkdir -p $(OUT)
	$(LSOPA) blend data_samples/walk.bvh data_samples/swing.bvh -o $(OUT)/walk_to_swing.bvh
	@echo "demo output: $(OUT)/walk_to_swing.bvh (walk, transition, swing; open it in any BVH player)"

test: $(VENV)/.installed
	$(BIN)/python -m pytest -q

bench: $(VENV)/.installed
	$(BIN)/python bench/bench_gpdm.py
	$(BIN)/python bench/bench_blend.py

samples: $(VENV)/.installed
	$(BIN)/python -m lsopa_cli.samples data_samples

clean:
	rm -rf $(BUILD) $(OUT)

# Batch blending: the rules for every pair are generated from PAIRS (see lsopa_cli/batch.py).
ifneq ($(filter batch,$(MAKECMDGOALS)),)
include $(BUILD)/batch.mk
endif

# Regenerated on every run (PAIRS, CONFIG or the paths may have changed), but replaced only when
# its content changes, so make does not restart for nothing.
$(BUILD)/batch.mk: $(PAIRS) $(VENV_STAMP) FORCE
	@mkdir -p $(BUILD)
	@$(LSOPA) batch-rules $(PAIRS) --config $(CONFIG) --build $(BUILD) --out $(OUT)/batch --lsopa $(LSOPA) > $@.tmp
	@if cmp -s $@.tmp $@; then rm $@.tmp; else mv $@.tmp $@; fi

.PHONY: FORCE
FORCE:
