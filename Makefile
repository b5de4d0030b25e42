# Two commands do everything on a fresh machine:  `make book`  and  `make test`.
PY      ?= python3
VENV    := .venv
VPY     := $(VENV)/bin/python
STAMP   := $(VENV)/.installed

.PHONY: book book-ci test lint baselines bench env clean

# (re)create the virtual environment when missing or when the pins change
$(STAMP): environment.txt pyproject.toml
	test -x $(VPY) || $(PY) -m venv $(VENV)
	$(VPY) -m pip install --quiet --upgrade pip
	$(VPY) -m pip install --quiet -r environment.txt
	$(VPY) -m pip install --quiet --no-deps --no-build-isolation -e . || $(VPY) -m pip install --quiet --no-deps -e .
	$(VPY) -m pip check
	touch $(STAMP)

env: $(STAMP)

## book: execute every notebook (thesis-length settings) and build _build/html; fails on any error or warning
book: $(STAMP)
	env -u MPLBACKEND $(VPY) tools/book.py --mode full

## book-ci: the same at the notebooks' cheap CI setting, into _build/ci/_build/html
book-ci: $(STAMP)
	env -u MPLBACKEND $(VPY) tools/book.py --mode ci --root _build/ci

## test: lint + the whole test suite (includes a CI-setting book build and the headless-Chromium check)
test: $(STAMP)
	$(VPY) -m ruff check rattle tests tools benchmarks
	env -u MPLBACKEND $(VPY) -m pytest

lint: $(STAMP)
	$(VPY) -m ruff check rattle tests tools benchmarks

## baselines: rebuild at the CI setting and copy its numbers and figures into tests/baselines (prints what moved)
baselines: book-ci
	$(VPY) tools/regression.py update --results _build/ci/_build/results

## bench: ratio benchmarks against SciPy (see benchmarks/README.md)
bench: $(STAMP)
	for b in benchmarks/bench_*.py; do $(VPY) $$b || exit 1; done

clean:
	rm -rf _build
