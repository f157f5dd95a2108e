# knode-bench: every target sets up .venv itself when it is missing or stale.
PY      ?= python3
VENV    := .venv
PYTHON  := $(VENV)/bin/python
STAMP   := $(VENV)/.installed
TORCH   := torch==2.13.0
comma   := ,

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

# The paper's studies (conf/experiment/*.yaml), each a Hydra multirun on all cores (joblib
# launcher). A re-run skips every job whose results exist for the same config hash.
STUDIES ?= outputs/studies
REPORT  ?= reports/paper
QUICK   ?= outputs/quick
RUN     := $(PYTHON) -m

define studies
	$(RUN) tasks.train       -m +experiment=train_models      study_root=$(1) $(2)
	$(RUN) tasks.open_loop   -m +experiment=open_loop_grid    study_root=$(1) $(3)
	$(RUN) tasks.closed_loop -m +experiment=closed_loop_grid  study_root=$(1) $(4)
	$(RUN) tasks.closed_loop -m +experiment=fig5_trajectories study_root=$(1) $(2)
	$(RUN) tasks.closed_loop -m +experiment=sample_complexity study_root=$(1) $(5)
	$(RUN) tasks.train       -m +experiment=physical_models   study_root=$(1) $(7)
	$(RUN) tasks.cascade     -m +experiment=physical_analog   study_root=$(1) $(7) $(8)
	$(RUN) reports.build --studies $(1) --out $(6)
endef

reproduce-paper: $(STAMP)  ## every study of the paper + reports/paper/REPORT.md (~37 min on 2 cores)
	$(call studies,$(STUDIES),,,,,$(REPORT))

reproduce-quick: $(STAMP)  ## the same pipeline on a reduced grid, 1 seed (~5 min) -> outputs/quick
	$(call studies,$(QUICK),seed=0,seed=0 radius=3 speed=0.5$(comma)1.0,seed=0 radius=3$(comma)4 speed=1.0,seed=0 model.data_fraction=0.0625$(comma)1.0,$(QUICK)/report,+cascade_data_duration=20 +cascade_val_duration=5,seed=0 duration=8 scenario=training_circle$(comma)large_circle)

clean:  ## remove run outputs (keeps .venv and the committed report)
	rm -rf outputs multirun .pytest_cache
