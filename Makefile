# quad-cascade: every target sets up what it needs on first use.
#   make demo   fly the default scenario over ROS 2 in periodic and event mode, print the table
#   make test   lint, then the whole test suite
#   make lint   ruff check and ruff format --check (make format rewrites)
#   make bench  the benchmarks under bench/ (not part of the tests)
#   make mutation  mutation score of the pure core against the fast tests (tools/mutation.py)
SHELL := /bin/bash
# No built-in rules: make would search them for each of the sources the build depends on (0.15 s
# of every ./quad command just to find the build up to date).
MAKEFLAGS += --no-builtin-rules
.SUFFIXES:
ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
VENV := $(ROOT)/.venv
# CPython 3.11, 3.12 or 3.13 (Jazzy's wheels exist for each on x86_64): PYTHON_BOOT=python3.12 make ...
PYTHON_BOOT ?= $(shell command -v python3.11 || command -v python3.12 || command -v python3.13 || command -v python3)
PINS_HASH := $(shell sha256sum $(ROOT)/requirements.txt | cut -c1-16)
VENV_STAMP := $(VENV)/.pins-$(PINS_HASH)
BUILD_STAMP := $(ROOT)/install/.quad-built
SOURCES := $(shell find $(ROOT)/src -type f -not -path '*/__pycache__/*' -not -name '*.pyc')

.PHONY: env demo test lint format bench mutation clean distclean
.DEFAULT_GOAL := demo

env: $(BUILD_STAMP)

$(VENV_STAMP): $(ROOT)/requirements.txt
	@echo "[setup] creating $(VENV) from requirements.txt (pins $(PINS_HASH))" >&2
	@$(PYTHON_BOOT) -c 'import sys; sys.exit(0 if (3, 11) <= sys.version_info[:2] <= (3, 13) else "quad-cascade needs CPython 3.11, 3.12 or 3.13 (the ROS 2 Jazzy wheels); found " + sys.version.split()[0] + " (set PYTHON_BOOT=python3.12, or see the README for a ROS 2 install)")'
	@rm -rf $(VENV) $(ROOT)/build $(ROOT)/install
	@$(PYTHON_BOOT) -m venv $(VENV)
	@$(VENV)/bin/python -m pip install -q --disable-pip-version-check -r $(ROOT)/requirements.txt
	@touch $@

$(BUILD_STAMP): $(VENV_STAMP) $(SOURCES)
	@echo "[setup] colcon build" >&2
	@cd $(ROOT) && source $(VENV)/bin/activate && \
	  colcon --log-base $(ROOT)/log build --base-paths src --build-base build --install-base install \
	    --event-handlers console_cohesion- summary- status- terminal_title- >$(ROOT)/log-colcon.txt 2>&1 \
	  || { cat $(ROOT)/log-colcon.txt >&2; exit 1; }
	@touch $@

demo: env
	@$(ROOT)/quad demo

test: env lint
	@cd $(ROOT) && ./quad test

lint: $(VENV_STAMP)
	@cd $(ROOT) && $(VENV)/bin/ruff check --quiet . && $(VENV)/bin/ruff format --check --quiet .

format: $(VENV_STAMP)
	@cd $(ROOT) && $(VENV)/bin/ruff format --quiet . && $(VENV)/bin/ruff check --fix --quiet .

bench: env
	@cd $(ROOT) && ./quad python bench/run_all.py

mutation: env
	@$(VENV)/bin/python -m pip install -q --disable-pip-version-check -r $(ROOT)/requirements-mutation.txt
	@cd $(ROOT) && ./quad python tools/mutation.py --json $(ROOT)/build/mutation-score.json

clean:
	rm -rf $(ROOT)/build $(ROOT)/install $(ROOT)/log $(ROOT)/log-colcon.txt

distclean: clean
	rm -rf $(VENV)
