# Two commands for a newcomer: `make run` and `make test`. Both create .venv on first use.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
# Every package the tests, the lint and the type checks run with, pinned exactly (see docs/lock.md).
LOCK   := requirements/lock.txt
PIP    := $(BIN)/python -m pip --disable-pip-version-check --require-virtualenv
# `make lock` refreshes every pin to the newest release; `make lock LOCK_FLAGS=` keeps the pins and only
# resolves what pyproject.toml changed.
LOCK_FLAGS ?= --upgrade
# The tests run on every core, one pytest-xdist worker a core; `make test PYTEST_WORKERS=` runs them one at a time.
PYTEST_WORKERS ?= -n auto

.PHONY: run test lint format bench clean lock test-oldest

# The lock alone decides what is installed (--no-deps); the package itself goes in last, built by the
# locked setuptools (--no-build-isolation), and pip check proves the lock is complete.
$(STAMP): pyproject.toml $(LOCK)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --no-deps -r $(LOCK)
	$(PIP) install --quiet --no-deps --no-build-isolation -e .
	$(PIP) check
	touch $(STAMP)

# The floors pyproject.toml declares, tested: the oldest runtime versions its ranges allow, with the locked
# test tools and installers, and the whole suite on them (not part of `make test`: a second set of wheels).
OLDEST := .venv-oldest
LOCKED_TOOLS := pytest pytest-qt pytest-xdist execnet hypothesis ruff mypy pip setuptools wheel
test-oldest: $(STAMP)
	test -x $(OLDEST)/bin/python || $(PYTHON) -m venv $(OLDEST)
	grep -E "^($$(echo $(LOCKED_TOOLS) | tr ' ' '|'))==" $(LOCK) > $(OLDEST)/locked-tools.txt
	$(BIN)/uv pip compile pyproject.toml requirements/build.in --extra test --python-version 3.11 --quiet \
		--resolution lowest-direct --no-header -c $(OLDEST)/locked-tools.txt -o $(OLDEST)/floors.txt
	$(OLDEST)/bin/python -m pip --disable-pip-version-check install --quiet --no-deps -r $(OLDEST)/floors.txt
	$(OLDEST)/bin/python -m pip --disable-pip-version-check install --quiet --no-deps --no-build-isolation -e .
	$(OLDEST)/bin/python -m pip --disable-pip-version-check check
	$(OLDEST)/bin/python -m pip --disable-pip-version-check list | grep -iE '^(numpy|pyside6|pyqtgraph|pillow|imageio)'
	QT_QPA_PLATFORM=offscreen $(OLDEST)/bin/python -m pytest -p no:cacheprovider $(PYTEST_WORKERS)

lock:
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --no-deps "$$(grep '^uv==' $(LOCK))"
	$(BIN)/uv pip compile pyproject.toml requirements/build.in --extra test --extra lock \
		--python-version 3.11 --universal --no-header $(LOCK_FLAGS) -o $(LOCK)

run: $(STAMP)
	$(BIN)/twolink

# Lint and type checks first: zero findings, or the tests do not run.
test: lint
	QT_QPA_PLATFORM=offscreen $(BIN)/python -m pytest $(PYTEST_WORKERS)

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
	QT_QPA_PLATFORM=offscreen $(BIN)/python benchmarks/bench_batch.py
	QT_QPA_PLATFORM=offscreen $(BIN)/python benchmarks/bench_scrub.py
	@if [ -f benchmarks/bench_gui.py ]; then QT_QPA_PLATFORM=offscreen $(BIN)/python benchmarks/bench_gui.py; fi
	QT_QPA_PLATFORM=offscreen $(BIN)/python benchmarks/bench_law.py
	QT_QPA_PLATFORM=offscreen $(BIN)/python benchmarks/bench_envelope.py
	QT_QPA_PLATFORM=offscreen $(BIN)/python benchmarks/bench_study.py
	$(BIN)/python benchmarks/bench_files.py

clean:
	rm -rf $(VENV) $(OLDEST) build *.egg-info .pytest_cache .mypy_cache .ruff_cache
