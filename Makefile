# Local virtual environment in .venv; every target installs what it needs.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test lint clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,parallel]'
	touch $(STAMP)

run: $(STAMP)  ## the main job: locking characteristics of the five differentials
	$(BIN)/python -m pipeline.characteristics --out outputs/characteristics

test: $(STAMP)  ## lint, then the whole test suite
	$(BIN)/python -m ruff check .
	$(BIN)/python -m pytest -q

clean:
	rm -rf $(VENV) outputs/*/
