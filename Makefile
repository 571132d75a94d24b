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

$(BUILD_STAMP): $(SOURCES) requirements.txt constraints.txt tools/bootstrap.sh tools/fix_cmake_exports.py
	@bash tools/bootstrap.sh
	$(ENV)
	echo "build: colcon build (symlink install)"
	colcon --log-base log build --symlink-install \
	  --cmake-args -DBUILD_TESTING=OFF -DPython3_EXECUTABLE=$(ROOT)/.venv/bin/python > log/colcon-build.txt 2>&1 \
	  || { cat log/colcon-build.txt; exit 1; }
	touch $(BUILD_STAMP)

build:
	@mkdir -p log
	flock log/.build.lock $(MAKE) --no-print-directory $(BUILD_STAMP)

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
