# foveacl: `make demo` and `make test` do all of their set-up on a fresh machine.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
INSTALLED := $(VENV)/.installed

.PHONY: demo test bench suites evaluation lint clean

$(INSTALLED): setup.cfg pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	touch $(INSTALLED)

DEMO := demo

# a head-on encounter against cumulus, simulated, detected, scored; then the frame budget
demo: $(INSTALLED)
	$(BIN)/foveacl devices
	$(BIN)/foveacl simulate --geometry headon --sky cumulus --seed 3 --out $(DEMO)/encounter
	mkdir -p $(DEMO)/tracks
	$(BIN)/foveacl detect $(DEMO)/encounter/img --out $(DEMO)/tracks/encounter.txt \
		--overlay $(DEMO)/overlay.mp4 --contact-sheet $(DEMO)/contact-sheet.png \
		--report $(DEMO)/report.json
	$(BIN)/foveacl evaluate $(DEMO)/encounter --results $(DEMO)/tracks --out $(DEMO)/evaluation
	$(BIN)/foveacl budget --stream 960x1280@20 --program detect
	@echo "demo: overlay $(DEMO)/overlay.mp4, contact sheet $(DEMO)/contact-sheet.png, plots in $(DEMO)/evaluation"

test: $(INSTALLED)
	$(BIN)/python -m pytest

bench: $(INSTALLED)
	$(BIN)/python -m pytest bench --benchmark-json=bench/results.json
	$(BIN)/python -m bench.report bench/results.json bench/RESULTS.md

# the protocol's suites (host/sim/protocol.py): dev (24 encounters) for tuning every default and
# sweep, test (24 encounters) and empty (10,450 frames of empty sky) for the reported numbers;
# each renders once (a stamp in its folder), WORKERS processes at a time (about 15 minutes each)
SUITES := suites
WORKERS ?= 2
PROTOCOL := dev test empty
$(SUITES)/%/.rendered: $(INSTALLED)
	$(BIN)/foveacl simulate --suite $* --workers $(WORKERS) --out $(SUITES)/$*
	touch $@

suites: $(foreach suite,$(PROTOCOL),$(SUITES)/$(suite)/.rendered)

# the detection targets, reported on test and empty only: ours beside the CMO baseline
evaluation: $(SUITES)/test/.rendered $(SUITES)/empty/.rendered
	for suite in test empty; do \
		$(BIN)/foveacl evaluate $(SUITES)/$$suite --baseline cmo --out bench/evaluation/$$suite \
			|| exit 1; \
	done

lint: $(INSTALLED)
	$(BIN)/ruff check .
	$(BIN)/lint-imports

clean:
	rm -rf $(VENV) $(DEMO) $(SUITES) build dist *.egg-info .pytest_cache .hypothesis .benchmarks
