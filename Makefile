# exo_pantoe: every target bootstraps what is missing (pinned venv, CMake-export fix, colcon
# build), then does its job. See README.md.
SHELL := /bin/bash
.ONESHELL:
.SHELLFLAGS := -eo pipefail -c
ROOT := $(CURDIR)
ENV := source $(ROOT)/tools/env.sh
STAMP := .venv/.exo_pantoe_stamp
SOURCES := $(shell find src -type f -not -path '*/__pycache__/*' -not -name '*.pyc' -not -path '*.egg-info*' 2>/dev/null)
BUILD_STAMP := install/.exo_pantoe_build

.PHONY: all setup build test lint typecheck pytest run bench clean lock

all: test

setup:
	@bash tools/bootstrap.sh

$(BUILD_STAMP): $(SOURCES) requirements.txt constraints.txt tools/bootstrap.sh tools/fix_cmake_exports.py tools/warm_kernels.py
	@bash tools/bootstrap.sh
	$(ENV)
	if [ -d build/exo_pantoe_msgs ]; then
	  echo "build: colcon build (symlink install) of exo_pantoe_msgs, exo_pantoe_control, exo_pantoe_sim"
	else
	  # measured: 1.5 min on an idle 2-core machine, 3.5 min with other builds running
	  echo "build: first colcon build: exo_pantoe_msgs generates and compiles its message code" \
	    "(C and Python type supports, about 1.5-4 min on 2 cores), then exo_pantoe_control and" \
	    "exo_pantoe_sim (about 10 s each); full log: log/colcon-build.txt"
	fi
	# The package start/finish lines (with their times) to the terminal, everything to the log
	{ colcon --log-base log build --symlink-install \
	    --cmake-args -DBUILD_TESTING=OFF -DPython3_EXECUTABLE=$(ROOT)/.venv/bin/python 2>&1 \
	    | tee log/colcon-build.txt \
	    | { grep --line-buffered -E '^(Starting|Finished|Failed|Aborted) ' || true; } \
	    | sed -u 's/^/build:   /'; } \
	  || { cat log/colcon-build.txt; exit 1; }
	# numba's compile cache of the SEA step (cold: about 4 s), so no node or test pays it
	python tools/warm_kernels.py | sed 's/^/build:   /'
	touch $(BUILD_STAMP)

# -s: a build with nothing to do says nothing ("make[1]: ... is up to date" otherwise)
build:
	@mkdir -p log
	flock log/.build.lock $(MAKE) -s --no-print-directory $(BUILD_STAMP)

lint: build
	@$(ENV)
	ruff check src tests bench tools
	ruff format --check src tests bench tools

typecheck: build
	@$(ENV)
	mypy

pytest: build
	@$(ENV)
	python -m pytest $(PYTEST_ARGS)

test: build
	@$(ENV)
	echo "== ruff"; ruff check src tests bench tools; ruff format --check src tests bench tools
	echo "== mypy"; mypy
	echo "== pytest"; python -m pytest $(PYTEST_ARGS)

run: build
	@$(ENV)
	exo-pantoe-run $(RUN_ARGS)

bench: build
	@$(ENV)
	python bench/run_all.py $(BENCH_ARGS)

lock:
	@bash tools/bootstrap.sh
	.venv/bin/python -m pip freeze --exclude pip --exclude setuptools --exclude wheel \
	  | sed '1i # Full pinned set (pip freeze of a venv built from requirements.txt on CPython 3.11).\n# Regenerate: make lock' > constraints.txt

clean:
	rm -rf build install log .mypy_cache .ruff_cache .pytest_cache
	find src tests bench tools -name __pycache__ -type d -prune -exec rm -rf {} +
	find src -name '*.egg-info' -type d -prune -exec rm -rf {} +
