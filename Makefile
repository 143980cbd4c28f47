# The README's two commands:  `make demo` (the main job on a small default)  and  `make test`.
# Both set up everything on a fresh machine: a virtual environment in .venv with hevo and its dependencies.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	touch $(STAMP)

# Evolve the "Turn Left" primitive of the double T-maze for a few generations, then post-evaluate it.
demo: $(STAMP)
	$(BIN)/hevo evolve examples/primitives/turn-left.yaml --runs 2 --generations 20 --out runs/demo-turn-left
	$(BIN)/hevo posteval runs/demo-turn-left --samples 40

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

test: lint
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python tools/bench_sim.py

clean:
	rm -rf $(VENV) runs
