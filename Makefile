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

# Evolve the monolithic double T-maze network for a few generations, then post-evaluate it.
demo: $(STAMP)
	$(BIN)/hevo evolve examples/primitives/solve-maze.yaml --runs 2 --generations 30 --samples 20 --out runs/demo-solve-maze
	$(BIN)/hevo posteval runs/demo-solve-maze --samples 25

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

test: lint
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python tools/bench_sim.py

clean:
	rm -rf $(VENV) runs
