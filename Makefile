# Set-up and the two everyday commands (README): `make eval` runs the main job (the 20-goal
# evaluation) on the shipped defaults, `make test` runs the tests. Both create .venv and install
# everything on first use: the checkout editable (`pip install -e`), so the package that runs is
# this working tree (setup.py maps planners/, baselines/ and worlds/ into crowdnav_bench) from any
# directory, the repository root included, and an edit needs no reinstall.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-editable

EVAL_OUT := results/make_eval

.PHONY: install eval demo test lint format bench clean experiments

# Reinstalled when the package's metadata changes. The stamp's name is new with the editable
# install, so a .venv made by the earlier non-editable recipe is converted on first use.
$(STAMP): pyproject.toml setup.py constraints.txt
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -c constraints.txt torch==2.13.0
	$(BIN)/pip install --quiet -c constraints.txt -e ".[test,ray]"
	# An earlier non-editable install leaves numba's cache files in site-packages/crowdnav_bench,
	# an empty package there that would hide the editable one.
	rm -rf $(VENV)/lib/python*/site-packages/crowdnav_bench
	touch $(STAMP)

install: $(STAMP)

eval: $(STAMP)
	rm -rf $(EVAL_OUT)
	$(BIN)/crowdnav-eval --planner blind,pure_pursuit,dwa,social_force,priest,crowdsurfer --peds 55 --world lobby \
		--seeds 1 --workers 2 --out $(EVAL_OUT)

demo: $(STAMP)
	$(BIN)/crowdnav-demo

# The paper's tables and figure, the six-world, imported-scenario, suite and robustness sweeps
# (experiments/); each script resumes where it stopped, so an interrupted run continues.
# After simulator changes: EXPERIMENTS_FLAGS=--fresh; after new weights of some planners:
# EXPERIMENTS_FLAGS=--fresh-planners=crowdsurfer,drl_vo (the other planners' runs stay).
EXPERIMENTS := table3_ablation table2_changed_map table1_comparison all_worlds imported_scenarios \
	compute_time difficulty interaction_suite robustness table3_latency perception_tracks
experiments: $(STAMP)
	for e in $(EXPERIMENTS); do $(BIN)/python experiments/$$e.py --no-progress $(EXPERIMENTS_FLAGS) || exit 1; done

# Tests run from the repository root against the editable install (this working tree); the
# plain non-editable install is CI's .ci/plain_install_check.
test: $(STAMP)
	$(BIN)/pytest -q -m "not slow"

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: $(STAMP)
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_env.py

clean:
	rm -rf $(VENV) build *.egg-info
