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

STUDY := outputs/paper

# The paper study: differential characteristics, Table 1's 15 corner runs and the 5 skid pan
# runs. A run that fails (e.g. a speed the car cannot hold) is a result: it is listed and the
# study goes on ("-"), so the failed rows reach the summaries.
run: $(STAMP)  ## the main job: the paper study
	$(BIN)/python -m pipeline.characteristics --out $(STUDY)/characteristics
	-$(BIN)/python run.py -m +experiment=table1 hydra.sweep.dir=$(STUDY)/table1
	-$(BIN)/python run.py -m +experiment=skidpan hydra.sweep.dir=$(STUDY)/skidpan

test: $(STAMP)  ## lint, then the whole test suite
	$(BIN)/python -m ruff check .
	$(BIN)/python -m pytest -q

clean:
	rm -rf $(VENV) outputs/*/
