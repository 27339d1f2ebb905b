# Every target sets up .venv first when it is missing, so a fresh clone needs only Python.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: help setup test test-all lint format bench paper baselines verify sweep engine docs clean

help:
	@echo "make bench   set up .venv and run the benchmark"
	@echo "make test    set up .venv and run the unit tests (minutes)"
	@echo "make test-all  every tier: unit, integration, slow, docs (what CI runs)"
	@echo "make lint    ruff check and format check"
	@echo "make paper   regenerate results/paper.md and results/figures/ (the paper's tables and figures)"
	@echo "make baselines  the QP scheme against ruckig, TOPP-RA, the trapezoid, and the real pulse loop: results/baselines.md"
	@echo "make verify  10,000 random adjustments batched, every guarantee checked: results/verify.md, .png;"
	@echo "             then the batch engine against its batched peers: results/peers.md"
	@echo "make engine  the engine against a bare compiled loop: results/engine.md"
	@echo "make docs    the documentation site into site/ (mkdocs build --strict); open site/index.html"
	@echo "make sweep   a 12-point grid x 1000 pairs, in-process and on 1 and 2 Dask workers: results/sweep.md, .png, sweep_scaling.png"

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[all,dev]'
	touch $(STAMP)

setup: $(STAMP)

# The tiers are tests/tiers.py's: `make test` the unit tier, `make test-all` every one.
test: $(STAMP)
	$(PY) -m pytest -q

test-all: $(STAMP)
	$(PY) -m pytest -q --tier all

lint: $(STAMP)
	$(VENV)/bin/ruff check statadj tests benchmarks reproduce examples
	$(VENV)/bin/ruff format --check statadj tests benchmarks reproduce examples

format: $(STAMP)
	$(VENV)/bin/ruff format statadj tests benchmarks reproduce examples
	$(VENV)/bin/ruff check --fix statadj tests benchmarks reproduce examples

bench: $(STAMP)
	$(PY) -m benchmarks --out results --rerun

paper: $(STAMP)
	$(PY) -m reproduce --out results

baselines: $(STAMP)
	$(PY) -m reproduce.baselines --out results

verify: $(STAMP)
	$(VENV)/bin/statadj verify --n 10000 --out results
	$(PY) -m benchmarks peers --n 100 --out results

sweep: $(STAMP)
	$(PY) -m benchmarks.sweep_scaling --out results

engine: $(STAMP)
	$(PY) -m benchmarks.engine_speed --out results

docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict

# Each kernel's disk cache is keyed on the sources it compiles (statadj/compiled.py): no edit needs a clean;
# `make clean` still drops it (<package>/__pycache__/compiled) with the venv, and any cache numba
# wrote itself. A cache in $NUMBA_CACHE_DIR, ~/.cache/statadj or the temp folder stays.
clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache
	find statadj benchmarks tests -type d -path '*/__pycache__/compiled' -prune -exec rm -rf {} +
	find statadj benchmarks tests -name '*.nbi' -delete -o -name '*.nbc' -delete
