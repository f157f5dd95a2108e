# knode-bench: every target sets up .venv itself when it is missing or stale.
PY      ?= python3
VENV    := .venv
PYTHON  := $(VENV)/bin/python
STAMP   := $(VENV)/.installed
TORCH   := torch==2.13.0

.PHONY: help venv test test-all bench acceptance closed-loop reproduce-quick reproduce-paper clean

help:  ## list the targets
	@grep -E '^[a-zA-Z_-]+:.*## ' $(MAKEFILE_LIST) | awk 'BEGIN {FS = ":.*## "}; {printf "  %-18s %s\n", $$1, $$2}'

$(STAMP): pyproject.toml
	test -x $(PYTHON) || $(PY) -m venv $(VENV)
	$(PYTHON) -m pip install -q --upgrade pip
	$(PYTHON) -m pip install -q $(TORCH)   # CPU build from disk first: keeps pip off CUDA wheels
	$(PYTHON) -m pip install -q -e '.[dev]'
	touch $(STAMP)

venv: $(STAMP)  ## create/refresh the virtual environment (.venv)

test: $(STAMP)  ## run the test suite (fast tiers; slow tests excluded)
	$(PYTHON) -m pytest -q

test-all: $(STAMP)  ## run every test, including those marked slow
	$(PYTHON) -m pytest -q -m ""

bench: $(STAMP)  ## performance figures and ratios (MPC solve times, real-time factor)
	$(PYTHON) -m benchmarks.run

closed-loop: $(STAMP)  ## one example flight: nominal MPC on a 5 m lemniscate
	$(PYTHON) -m tasks.closed_loop model=nominal traj=lemniscate radius=5 speed=1.0

acceptance: $(STAMP)  ## learned-dynamics acceptance: medians over 3 seeds of DTW vs nominal
	$(PYTHON) -m benchmarks.acceptance

reproduce-quick: $(STAMP)  ## minutes-long smoke version of reproduce-paper
	$(PYTHON) -m tasks.closed_loop -m model=nominal,gp,knode traj=circle,lemniscate radius=3,6 duration=10 progress=false

reproduce-paper: $(STAMP)  ## regenerate the paper's studies available so far (see README status)
	$(PYTHON) -m tasks.closed_loop -m model=nominal,oracle,gp,knode,knode_paper traj=circle,lemniscate radius=2,3,4,5,6,7 speed=0.5,0.75,1.0,1.25,1.5,1.75 progress=false

clean:  ## remove run outputs (keeps .venv)
	rm -rf outputs multirun .pytest_cache
