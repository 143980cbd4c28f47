# The README's two commands:  `make demo` (the main job on a small default)  and  `make test`.
# Both set up everything on a fresh machine: a virtual environment in .venv with hevo and its dependencies.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint bench clean firmware toolchains

# The embedded half's compilers and simulators, from Debian: installed when missing (as root), else the exact
# command to run.  `make demo` and `make test` depend on them.
TOOLS := gcc avr-gcc simavr arm-none-eabi-gcc qemu-system-arm chromium chromedriver
APT := gcc make gcc-avr avr-libc simavr gcc-arm-none-eabi qemu-system-arm chromium chromium-driver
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

$(STAMP): pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -c constraints.txt -e '.[dev]'
	touch $(STAMP)

# The main job on a small default: a small fresh evolution of the hybrid T-maze controller (Fig. 6: an
# arbitrator over three preprogrammed primitives), then the shipped paper-scale one onto the robot's path:
# exported as fixed-point C, checked bit for bit against the Python reference on host, AVR and Cortex-M4,
# built into every firmware target, and driven off board against the virtual e-puck, one episode per light
# configuration.  The shipped result (examples/tmaze-hybrid/trained) stays untouched.
DEMO := runs/demo
demo: $(STAMP) toolchains
	$(BIN)/hevo evolve examples/tmaze-hybrid/tree.yaml --runs 2 --generations 10 --population 40 --samples 10 \
		--results $(DEMO)/trained --work $(DEMO)/work
	$(BIN)/hevo export --target epuck examples/tmaze-hybrid/tree.yaml --out $(DEMO)/export --verify 2000
	$(MAKE) -s -C firmware GEN=$(CURDIR)/$(DEMO)/export BUILD=$(CURDIR)/$(DEMO)/firmware
	$(BIN)/python tools/demo_offboard.py examples/tmaze-hybrid/tree.yaml
	@echo "to flash (docs/firmware.md): the controller $(DEMO)/export/hevo_tmaze_hybrid.c with firmware/; for the"
	@echo "  e-puck2: make -C firmware GEN=$(CURDIR)/$(DEMO)/export EPUCK2_LIB=DIR epuck2 -> build/epuck2/build/hevo.elf"
	@echo "  e-puck1: make -C firmware GEN=$(CURDIR)/$(DEMO)/export XC16=DIR EPUCK1_LIB=DIR epuck1 -> build/firmware-epuck1.hex"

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
