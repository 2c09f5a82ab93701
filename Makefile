# Two commands for a newcomer: `make run` and `make test`. Both create .venv on first use.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: run test lint format bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/twolink

# Lint and type checks first: zero findings, or the tests do not run.
test: lint
	QT_QPA_PLATFORM=offscreen $(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

# Rewrites files: ruff's safe fixes, then the formatter.
format: $(STAMP)
	$(BIN)/ruff check --fix .
	$(BIN)/ruff format .

bench: $(STAMP)
	QT_QPA_PLATFORM=offscreen $(BIN)/python benchmarks/bench_core.py
	QT_QPA_PLATFORM=offscreen $(BIN)/python benchmarks/bench_scrub.py
	@if [ -f benchmarks/bench_gui.py ]; then QT_QPA_PLATFORM=offscreen $(BIN)/python benchmarks/bench_gui.py; fi
	QT_QPA_PLATFORM=offscreen $(BIN)/python benchmarks/bench_law.py
	QT_QPA_PLATFORM=offscreen $(BIN)/python benchmarks/bench_envelope.py

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .mypy_cache .ruff_cache
