# tonekit — one entry point for setting up, running, testing and benchmarking.
#   make gallery   set up .venv and run the main job (renders + checks every paper figure)
#   make test      set up .venv and run the test suite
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

.PHONY: all gallery run sheet test bench lint system clean

all: test

system:
	@PYTHON=$(PYTHON) VENV=$(VENV) bash scripts/check_system.sh

$(STAMP): pyproject.toml
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else "tonekit needs Python >= 3.11, found " + sys.version.split()[0])'
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test,bench,cluster]'
	@touch $(STAMP)

run: gallery
gallery: system $(STAMP)
	$(BIN)/tonekit gallery --out $(OUT)/gallery
	@echo "open $(OUT)/gallery/index.html"

sheet: system $(STAMP)
	@mkdir -p $(OUT)
	$(BIN)/tonekit texture sheet -o $(OUT)/sheet.png

test: system $(STAMP)
	$(BIN)/python -m pytest

bench: system $(STAMP)
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

clean:
	rm -rf $(OUT) .pytest_cache build *.egg-info
