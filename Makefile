# Two commands do all the set-up on a fresh machine: `make demo` and `make test`.
# Each creates .venv and installs on first use (torch pinned and installed first).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
# -qq: errors only. With -q, pip still prints a warning per package for every package index
# it is configured with but that lacks the package (about 90 lines on a first install).
PIP := $(PY) -m pip install -qq --disable-pip-version-check
# The entry points set the rest themselves (vilabot_warp/runtime.py); this shares Warp's
# compiled kernels between the demo, the tests and the benchmarks.
export WARP_CACHE_PATH ?= $(CURDIR)/.warp_cache

.PHONY: demo test bench venv clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	@echo "installing into $(VENV) (first use only; a few minutes)"
	$(PIP) --upgrade pip
	$(PIP) torch==2.13.0
	$(PIP) -e '.[test,bench]'
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/vilabot demo --out out/demo

test: $(STAMP)
	$(PY) -m pytest -q -n 2 tests

# Refreshes the committed figures in kernels/results/ (a plain `python kernels/bench_*.py`
# writes to out/bench/ or prints only).
bench: $(STAMP)
	$(PY) kernels/bench_raycast.py --json kernels/results/bench_raycast.json
	$(PY) kernels/bench_env.py --json kernels/results/env.json
	$(PY) kernels/bench_train.py --json kernels/results/train.json

clean:
	rm -rf $(VENV) out .warp_cache
