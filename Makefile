# knode-bench: every target sets up .venv itself when it is missing or stale.
PY      ?= python3
VENV    := .venv
PYTHON  := $(VENV)/bin/python
STAMP   := $(VENV)/.installed
TORCH   := torch==2.13.0
WARM    := import sys; sys.dont_write_bytecode = False; import

.PHONY: help venv test test-all bench acceptance closed-loop reproduce-quick reproduce-paper reproduce-all studies real-data bench-extra clean

help:  ## list the targets
	@grep -E '^[a-zA-Z_-]+:.*## ' $(MAKEFILE_LIST) | awk 'BEGIN {FS = ":.*## "}; {printf "  %-18s %s\n", $$1, $$2}'

$(STAMP): pyproject.toml
	test -x $(PYTHON) || $(PY) -m venv $(VENV)
	$(PYTHON) -m pip install -q --upgrade pip
	# --no-compile: Python compiles what it imports on first use instead of pip compiling
	# every module of every package (torch alone: 64 s -> 21 s to install here)
	$(PYTHON) -m pip install -q --no-compile $(TORCH)   # CPU build from disk first: keeps pip off CUDA wheels
	$(PYTHON) -m pip install -q --no-compile -e '.[dev]'
	# ...but where PYTHONDONTWRITEBYTECODE is set (as on these machines) nothing would ever write
	# the bytecode, and every process, sweep workers and test subprocesses alike, would compile
	# torch and the rest from source (~25 s of imports instead of ~9 s): write it once, for
	# the modules the suite imports (two processes side by side; torch._dynamo: every first
	# optimizer of a process loads it, 9 s from source, 2.5 s from bytecode)
	$(PYTHON) -c "$(WARM) torch, torch._dynamo, sklearn.gaussian_process" & first=$$!; \
	$(PYTHON) -c "$(WARM) casadi, scipy.integrate, scipy.optimize, scipy.signal, pandas, \
	  pyarrow.parquet, numba, rerun, hydra, hydra_plugins.hydra_joblib_launcher, omegaconf, \
	  joblib, matplotlib.pyplot, tslearn.metrics, rotorpy" && wait $$first
	touch $(STAMP)

venv: $(STAMP)  ## create/refresh the virtual environment (.venv)

# Tests run on TEST_WORKERS processes (pytest-xdist), a test file per worker at a time
# (module fixtures stay in one process); TEST_WORKERS=0 runs them all in this one.
TEST_WORKERS ?= 2
PYTEST := $(PYTHON) -m pytest -q -n $(TEST_WORKERS) --dist loadfile

test: $(STAMP)  ## run the test suite (fast tiers; slow tests excluded)
	$(PYTEST)

test-all: $(STAMP)  ## run every test, including those marked slow (installs the Ray launcher)
	$(PYTHON) -m pip install -q --no-compile -e '.[dev,cluster]'
	$(PYTEST) -m ""

bench: $(STAMP)  ## performance figures and ratios (MPC solve times, per-job overhead, training)
	$(PYTHON) -m benchmarks.overhead
	$(PYTHON) -m benchmarks.speedups
	$(PYTHON) -m benchmarks.run

bench-extra: $(STAMP)  ## the bench-only extra: l4casadi, built against the installed torch
	$(PYTHON) -m pip install -q "scikit-build==0.17.6" "cmake>=3.27" "ninja>=1.11"
	CMAKE_POLICY_VERSION_MINIMUM=3.5 $(PYTHON) -m pip install --no-build-isolation "l4casadi==2.0.0"

closed-loop: $(STAMP)  ## one example flight: nominal MPC on a 5 m lemniscate
	$(PYTHON) -m tasks.closed_loop model=nominal traj=lemniscate radius=5 speed=1.0

acceptance: $(STAMP)  ## learned-dynamics acceptance: medians over 3 seeds of DTW vs nominal
	$(PYTHON) -m benchmarks.acceptance

# Studies are found from their own conf/experiment/<study>.yaml (meta: scope, order, task,
# quick grid); each runs as a Hydra multirun on all cores. A re-run skips every job whose
# results exist for the same config hash. The report reads the study tables only.
STUDIES ?= outputs/studies
REPORT  ?= reports/paper
QUICK   ?= outputs/quick
PIPELINE := $(PYTHON) -m knode_bench.experiments.pipeline

reproduce-paper: $(STAMP)  ## the paper's studies (meta.scope=paper) + reports/paper/REPORT.md
	$(PIPELINE) --scope paper --root $(STUDIES)
	$(PYTHON) -m reports.build --studies $(STUDIES) --out $(REPORT)

reproduce-all: $(STAMP)  ## every study, the paper's and beyond it, + reports/paper/REPORT.md
	$(PIPELINE) --scope all --root $(STUDIES)
	$(PYTHON) -m reports.build --studies $(STUDIES) --out $(REPORT)

reproduce-quick: $(STAMP)  ## every study on its tiny grid (meta.quick), 1 seed -> outputs/quick
	$(PIPELINE) --scope all --quick --root $(QUICK)
	$(PYTHON) -m reports.build --studies $(QUICK) --out $(QUICK)/report

studies: $(STAMP)  ## list the studies the pipeline knows (from conf/experiment/*.yaml)
	@$(PIPELINE) --scope all --list

real-data: $(STAMP)  ## the real flights into data/nanodrone-sysid (from KNODE_BENCH_REAL_DATA, or the upstream's git-lfs)
	$(PYTHON) -m knode_bench.plants.nanodrone_fetch --out data/nanodrone-sysid

clean:  ## remove run outputs (keeps .venv and the committed report)
	rm -rf outputs multirun .pytest_cache
