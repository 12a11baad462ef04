# Two entry points for a fresh machine (see README):
#   make demo  - create .venv, install feedsim, run drop-test and write an MCAP + RRD under recordings/
#   make test  - create .venv, install feedsim with its test tools, run ruff and the test suite
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
BASE := $(VENV)/.installed-base
STAMP := $(VENV)/.installed

.PHONY: venv demo test lint bench clean viewer-test

# feedsim and its runtime dependencies only: what `make demo` needs.
$(BASE): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e .
	touch $(BASE)

# plus the test tools and the optional Ray executor (the suite checks Ray against the local pool).
$(STAMP): $(BASE)
	$(BIN)/pip install -q -e '.[test,ray]'
	touch $(STAMP)

venv: $(STAMP)

demo: $(BASE)
	MUJOCO_GL=egl $(BIN)/feedsim run drop-test --seed 7 --out recordings/drop-test.mcap
	$(BIN)/feedsim play recordings/drop-test.mcap --save recordings/drop-test.rrd --foxglove-layout recordings/drop-test.foxglove.json
	@echo "wrote recordings/drop-test.mcap and recordings/drop-test.rrd (view: $(BIN)/rerun recordings/drop-test.rrd; Foxglove: open the .mcap, import recordings/drop-test.foxglove.json)"

lint: $(STAMP)
	$(BIN)/ruff check feedsim scenarios tests benchmarks && $(BIN)/lint-imports --no-cache

test: lint
	MUJOCO_GL=egl $(BIN)/python -m pytest -q

# The real Rerun viewer, headless (Xvfb + Mesa lavapipe): screenshots of drop-test seed 7 (the
# demo's run) and a short upm-bowtie checked by their pixels, saved as recordings/viewer-*.png.
viewer-test: $(STAMP)
	MUJOCO_GL=egl RERUN_ANALYTICS=0 $(BIN)/python -m pytest -q -m "slow or not slow" tests/test_viewer.py

bench: $(STAMP)
	for b in benchmarks/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache .hypothesis
