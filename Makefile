# foveacl: `make demo` and `make test` do all of their set-up on a fresh machine.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
INSTALLED := $(VENV)/.installed

.PHONY: demo test bench lint clean

$(INSTALLED): setup.cfg pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	touch $(INSTALLED)

demo: $(INSTALLED)
	$(BIN)/foveacl devices
	$(BIN)/foveacl ops
	$(BIN)/foveacl budget --stream 3x1920x1080@16.6 --program paper

test: $(INSTALLED)
	$(BIN)/python -m pytest

bench: $(INSTALLED)
	$(BIN)/python -m pytest bench --benchmark-json=bench/results.json
	$(BIN)/python bench/report.py bench/results.json bench/RESULTS.md

lint: $(INSTALLED)
	$(BIN)/ruff check .

clean:
	rm -rf $(VENV) build dist *.egg-info .pytest_cache .hypothesis .benchmarks
