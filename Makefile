# Two entry points for a fresh machine (Python 3.11, pip, a C compiler):
#   make demo   installs pancat into .venv and runs the main job on the embedded defaults
#   make test   installs the test extras into .venv, runs the linters (ruff, mypy: seconds
#               with a warm cache) while the kernels compile, then the whole test suite
# Also: make lint (ruff + mypy alone), make docs (the site, offline, --strict), make bench.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
OUT    ?= runs

.PHONY: demo test lint lint-only docs bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

demo: $(BIN)/python
	$(BIN)/python -m pip install --quiet .
	$(BIN)/pancat study pombo2009 --out $(OUT)/pombo2009 --rerun $(OUT)/pombo2009/pombo2009.rrd

# the kernels compile (python -m pancat.precompile) on one core while the linters run on
# the other; both must succeed before the suite starts
test: $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[dev]"
	OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 $(BIN)/python -m pancat.precompile & warm=$$!; \
	  $(MAKE) --no-print-directory lint-only; lint=$$?; \
	  wait $$warm && test $$lint -eq 0
	OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MPLBACKEND=Agg $(BIN)/python -m pytest -q

lint: $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[dev]"
	$(MAKE) --no-print-directory lint-only

lint-only:
	$(BIN)/ruff check pancat wind tests benchmarks docs/gen_pages.py
	$(BIN)/mypy

# The documentation site, built offline (no object inventory is fetched) into site/.
docs: $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[dev]"
	$(BIN)/python docs/gen_pages.py
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

bench: $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[dev]"
	for b in benchmarks/bench_*.py; do OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) $(OUT) build dist site *.egg-info
