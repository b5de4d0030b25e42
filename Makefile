# Two commands do everything on a fresh machine:  `make book`  and  `make test`.
PY      ?= python3
VENV    := .venv
VPY     := $(VENV)/bin/python
STAMP   := $(VENV)/.installed

.PHONY: book book-ci test lint baselines bench env clean lab app

# (re)create the virtual environment when missing or when the pins change
$(STAMP): environment.txt pyproject.toml
	test -x $(VPY) || $(PY) -m venv $(VENV)
	$(VPY) -m pip install --quiet --upgrade pip
	$(VPY) -m pip install --quiet -r environment.txt
	$(VPY) -m pip install --quiet --no-deps --no-build-isolation -e . || $(VPY) -m pip install --quiet --no-deps -e .
	$(VPY) -m pip check
	$(VPY) tools/warm_kernels.py
	$(VPY) tools/vendor_assets.py > /dev/null || echo "[env] page assets not fetched (npm?): the first book build retries"
	touch $(STAMP)

env: $(STAMP)

## book: execute every notebook (thesis-length settings) and build _build/html; fails on any error or warning
book: $(STAMP)
	env -u MPLBACKEND $(VPY) tools/book.py --mode full

## book-ci: the same at the notebooks' cheap CI setting, into _build/ci/_build/html
book-ci: $(STAMP)
	env -u MPLBACKEND $(VPY) tools/book.py --mode ci --root _build/ci

## test: lint + the whole test suite: the unit tests, a CI-setting book build with RATTLE_PERTURB=1e-12
## (seed 1000; the caller's RATTLE_PERTURB wins) and its regression, the headless-Chromium check, and the
## exact-solver tests with numba's JIT off (NUMBA_DISABLE_JIT=1); the runs go side by side in the
## background (tests/conftest.py)
test: $(STAMP)
	$(VPY) -m ruff check rattle tests tools benchmarks
	env -u MPLBACKEND OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 $(VPY) -m pytest

lint: $(STAMP)
	$(VPY) -m ruff check rattle tests tools benchmarks

## baselines: rebuild at the CI setting, run the notebooks again with RATTLE_PERTURB=1e-12 and seeds 1-7,
## copy numbers, figures and the measured spread into tests/baselines (prints what moved and any quantity
## whose tolerance class the spread contradicts)
SEEDS := 1 2 3 4 5 6 7
baselines: book-ci
	for s in $(SEEDS); do env -u MPLBACKEND $(VPY) tools/book.py --mode ci --results-only _build/perturbed/seed$$s \
	    --perturb 1e-12 --seed $$s || exit 1; done
	$(VPY) tools/regression.py update --results _build/ci/_build/results \
	    --perturbed $(foreach s,$(SEEDS),_build/perturbed/seed$(s))

## lab: JupyterLab from the pinned environment, widgets live; notebook outputs are stripped on commit
## (nbstripout installed as this clone's git filter)
LAB_PORT ?= 8888
ROOT_FLAG := $(shell [ "$$(id -u)" = 0 ] && echo --allow-root)
lab: $(STAMP)
	$(VPY) -m nbstripout --install
	$(VENV)/bin/jupyter lab --no-browser --ServerApp.ip=127.0.0.1 --ServerApp.port=$(LAB_PORT) $(ROOT_FLAG) \
	    notebooks/ app/rattle_explorer.ipynb

## app: the rattle explorer dashboard (Voilà) at http://127.0.0.1:$(APP_PORT)/ ; Ctrl-C stops it
APP_PORT ?= 8866
app: $(STAMP)
	@echo "[app] serving the rattle explorer at http://127.0.0.1:$(APP_PORT)/  (Ctrl-C stops it)"
	env -u MPLBACKEND $(VENV)/bin/voila app/rattle_explorer.ipynb --port=$(APP_PORT) --no-browser --Voila.ip=127.0.0.1

## bench: ratio benchmarks against SciPy (see benchmarks/README.md)
bench: $(STAMP)
	for b in benchmarks/bench_*.py; do $(VPY) $$b || exit 1; done

clean:
	rm -rf _build
