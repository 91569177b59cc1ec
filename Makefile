# The two set-up commands of the README, and the project's other chores.
# Each target creates .venv when it is missing and installs cellact into it.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: demo test bench lint clean

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[test]'
	@touch $(STAMP)

## demo: the main job, the report of the built-in default design (the paper's prototype)
demo: $(STAMP)
	$(BIN)/cellact report -o report
	@echo "open report/index.html"

## test: the whole test suite
test: $(STAMP)
	$(BIN)/python -m pytest -q

## bench: timing targets (not part of the tests)
bench: $(STAMP)
	$(BIN)/python benchmarks/run.py

lint: $(STAMP)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[dev]'
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/mypy src

clean:
	rm -rf $(VENV) report .pytest_cache .hypothesis
