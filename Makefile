# The two commands of the README:  make run  (the main job)  and  make test.
# Each creates .venv and installs hsi_pin into it (non-editable, so the tests
# exercise the package as users get it, package data included).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.hsi_pin-installed
OUT    ?= hsi_out
SOURCES := pyproject.toml $(shell find hsi_pin -type f -not -path '*/__pycache__/*')

.PHONY: run test lint bench validate clean

$(STAMP): $(SOURCES)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check '.[dev]'
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/hsi-pin run --out $(OUT)

test: $(STAMP)
	$(BIN)/ruff check hsi_pin tests benchmarks validation
	$(BIN)/pytest -q

bench: $(STAMP)
	for b in benchmarks/bench_*.py; do $(BIN)/python $$b || exit 1; done

validate: $(STAMP)
	$(BIN)/python validation/reproduce_paper.py

clean:
	rm -rf $(VENV) build *.egg-info $(OUT)
