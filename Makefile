# The README's two commands:  `make demo` (the main job on a small default)  and  `make test`.
# Both set up everything on a fresh machine: a virtual environment in .venv with hevo and its dependencies.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint bench clean firmware toolchains

# The embedded half's compilers and simulators, from Debian: installed when missing (as root), else the exact
# command to run.  `make demo` and `make test` depend on them.
TOOLS := gcc avr-gcc simavr arm-none-eabi-gcc qemu-system-arm
APT := gcc make gcc-avr avr-libc simavr gcc-arm-none-eabi qemu-system-arm
toolchains:
	@missing=""; for t in $(TOOLS); do command -v $$t >/dev/null 2>&1 || missing="$$missing $$t"; done; \
	if [ -n "$$missing" ]; then \
		if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
			echo "installing the toolchains (missing:$$missing)"; \
			apt-get update -qq && apt-get install -y --no-install-recommends $(APT); \
		else \
			echo "missing:$$missing. Install them with:"; \
			echo "  sudo apt-get install -y --no-install-recommends $(APT)"; exit 2; \
		fi; \
	fi

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	touch $(STAMP)

# The embedded path end to end on a small default: evolve the hybrid T-maze controller (Fig. 6: an arbitrator
# over three preprogrammed primitives) at a small scale, export it as fixed-point C with its footprint, build the
# firmware targets, and check the C bit for bit against the Python reference on host, AVR and Cortex-M4.
# The shipped, paper-scale result (examples/tmaze-hybrid/trained) stays untouched.
demo: $(STAMP) toolchains
	$(BIN)/hevo evolve examples/tmaze-hybrid/tree.yaml --runs 2 --generations 15 --population 50 --samples 20 \
		--results runs/demo/trained --work runs/demo/work
	$(BIN)/hevo export --target epuck examples/tmaze-hybrid/tree.yaml --runs 2 --generations 15 --population 50 \
		--samples 20 --results runs/demo/trained --out runs/demo/export --verify 10000
	$(MAKE) -C firmware GEN=$(CURDIR)/runs/demo/export BUILD=$(CURDIR)/runs/demo/firmware

# Export the shipped hybrid T-maze controller and build every firmware target from it.
firmware: $(STAMP) toolchains
	$(BIN)/hevo export --target epuck examples/tmaze-hybrid/tree.yaml --out export/tmaze-hybrid
	$(MAKE) -C firmware GEN=$(CURDIR)/export/tmaze-hybrid BUILD=$(CURDIR)/export/tmaze-hybrid/build

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

test: lint toolchains
	HEVO_REQUIRE_TOOLCHAINS=1 $(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python tools/bench_sim.py
	$(BIN)/python tools/bench_tree.py

clean:
	rm -rf $(VENV) runs export
