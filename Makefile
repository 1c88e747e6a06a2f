# The two commands of the README: `make demo` and `make test`.
# Both create .venv on first use; constraints.txt pins the CPU build of torch.

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
STAMP := $(VENV)/.installed

.PHONY: demo test bench lint format clean

$(STAMP): pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --upgrade pip
	$(PIP) install --quiet -c constraints.txt -e ".[test,ray]"
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/safegrasp demo

test: $(STAMP)
	$(PY) -m pytest

# Bench-only baselines (no dependency of safegrasp): panda-gym for the env ratio.
bench: $(STAMP)
	$(PIP) install --quiet -c constraints.txt panda-gym
	$(PY) benchmarks/env_throughput.py

lint: $(STAMP)
	$(VENV)/bin/ruff check safegrasp tests benchmarks
	$(VENV)/bin/ruff format --check safegrasp tests benchmarks

format: $(STAMP)
	$(VENV)/bin/ruff format safegrasp tests benchmarks
	$(VENV)/bin/ruff check --fix safegrasp tests benchmarks

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache
