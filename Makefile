# tonekit — one entry point for setting up, running, testing and benchmarking.
#   make gallery   set up .venv and run the main job (renders + checks every paper figure)
#   make test      set up .venv (and .venv-blender) and run the whole test suite, browser
#                  (chromium) and Blender (bpy) suites included, and every docstring example
#                  of the packages (tests/test_doctests.py); `make test-fast` leaves the
#                  browser and Blender suites out (pytest -m "not browser and not blender")
#   make sheet     contact sheet of every texture generator
#   make bench     set up .venv (with benchmark extras) and run every benchmark
#   make lint      ruff (pinned in the test extra, so a fresh clone lints like this tree)
# gallery and test first install the missing system packages (EGL + Mesa for headless
# OpenGL, and python3-venv before the first .venv) with apt-get when they can (root or
# passwordless sudo), saying what they install; otherwise they print the command to run
# (scripts/check_system.sh; TONEKIT_NO_INSTALL=1 only checks).
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.tonekit-installed
OUT    ?= out
# Blender 5 as a Python module (pip's bpy) pins numpy < 2, so it lives in its own venv; the
# Blender export test runs the exported script with it (TONEKIT_BLENDER_PYTHON overrides).
BLENDER_VENV  ?= .venv-blender
BLENDER_BPY   ?= bpy==5.0.1
BLENDER_STAMP := $(BLENDER_VENV)/.bpy-installed

.PHONY: all gallery run sheet test test-fast bench lint system system-browser blender clean

all: test

system:
	@PYTHON=$(PYTHON) VENV=$(VENV) bash scripts/check_system.sh

system-browser:
	@PYTHON=$(PYTHON) VENV=$(VENV) bash scripts/check_system.sh --browser

$(BLENDER_STAMP):
	@test -x $(BLENDER_VENV)/bin/python || $(PYTHON) -m venv $(BLENDER_VENV)
	$(BLENDER_VENV)/bin/python -m pip install -q '$(BLENDER_BPY)'
	@touch $(BLENDER_STAMP)

blender: $(BLENDER_STAMP)

$(STAMP): pyproject.toml
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else "tonekit needs Python >= 3.11, found " + sys.version.split()[0])'
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test,bench,cluster,studio,browser]'
	@touch $(STAMP)

run: gallery
gallery: system $(STAMP)
	$(BIN)/tonekit gallery --out $(OUT)/gallery
	@echo "open $(OUT)/gallery/index.html"

sheet: system $(STAMP)
	@mkdir -p $(OUT)
	$(BIN)/tonekit texture sheet -o $(OUT)/sheet.png

test: system system-browser $(STAMP) $(BLENDER_STAMP)
	$(BIN)/python -m pytest

test-fast: system $(STAMP)
	$(BIN)/python -m pytest -m "not browser and not blender"

bench: system $(STAMP)
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

clean:
	rm -rf $(OUT) .pytest_cache build *.egg-info
