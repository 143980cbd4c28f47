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

# Evolve the hybrid T-maze controller (Fig. 6: an arbitrator over three preprogrammed primitives) at a small
# scale, post-evaluate it and print its solve rate; the shipped, paper-scale result stays untouched.
demo: $(STAMP)
	$(BIN)/hevo evolve examples/tmaze-hybrid/tree.yaml --runs 2 --generations 15 --population 50 --samples 20 \
		--results runs/demo/trained --work runs/demo/work

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

test: lint
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python tools/bench_sim.py
	$(BIN)/python tools/bench_tree.py

clean:
	rm -rf $(VENV) runs
