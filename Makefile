# Two commands do all the set-up on a fresh machine: `make demo` and `make test`.
# Each creates .venv and installs on first use (torch pinned and installed first).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
export TI_SKIP_VERSION_CHECK := ON
export HF_HUB_OFFLINE := 1
export WARP_CACHE_PATH ?= $(CURDIR)/.warp_cache

.PHONY: demo test bench venv clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q -e '.[test,bench]'
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/vilabot demo --out out/demo

test: $(STAMP)
	$(PY) -m pytest -q -n 2 tests

bench: $(STAMP)
	$(PY) kernels/bench_raycast.py
	$(PY) kernels/bench_env.py --json kernels/results/env.json

clean:
	rm -rf $(VENV) out .warp_cache
