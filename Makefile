# Every target sets up .venv first when it is missing, so a fresh clone needs only Python.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: help setup test lint format bench clean

help:
	@echo "make bench   set up .venv and run the benchmark"
	@echo "make test    set up .venv and run the tests"
	@echo "make lint    ruff check and format check"

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[all,dev]'
	touch $(STAMP)

setup: $(STAMP)

test: $(STAMP)
	$(PY) -m pytest -q

lint: $(STAMP)
	$(VENV)/bin/ruff check statadj tests
	$(VENV)/bin/ruff format --check statadj tests

format: $(STAMP)
	$(VENV)/bin/ruff format statadj tests
	$(VENV)/bin/ruff check --fix statadj tests

bench: $(STAMP)
	$(VENV)/bin/statadj simulate --solver e47 --lam 1 --tau 10

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache
