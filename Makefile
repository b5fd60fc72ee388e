# The two commands: `make run` (set-up + one goal-search trial through the ROS graph) and
# `make test` (set-up + the whole suite; `make test-fast`: no ROS, nothing slow). Set-up is
# idempotent and incremental.
SHELL := /bin/bash
.DEFAULT_GOAL := run
ENV := source scripts/env.sh &&

.PHONY: setup run test test-fast bench soak clean reproduce results sweep-chain-formation
.PHONY: sweep-goal-search

setup:
	@bash scripts/setup.sh

run: setup
	@$(ENV) experiment trial --config experiment_manager/config/make_run.yaml \
	  --bag bags/make_run --overwrite --progress --picture

test: setup
	@$(ENV) python -m pytest tests; rc=$$?; \
	  if [ $$rc = 5 ]; then echo 'make test: pytest collected no tests' >&2; fi; exit $$rc

# The tests that need no ROS and are quick (markers: tests/conftest.py), for the edit-test loop.
test-fast: setup
	@$(ENV) python -m pytest -m 'not ros and not slow' tests; rc=$$?; \
	  if [ $$rc = 5 ]; then echo 'make test-fast: pytest collected no tests' >&2; fi; exit $$rc

bench: setup
	@$(ENV) python bench/run_all.py

# 50 short ROS-graph trials back to back in one sweep, checked for leaked processes, threads,
# fds, /dev/shm entries, domain leases and memory (docs/reliability.md); ~10-15 min.
# SOAK_ARGS='--trials 10' for a shorter one.
soak: setup
	@$(ENV) python bench/soak.py $(SOAK_ARGS)

# The reproduction behind docs/results.md (hours; rerun to resume where it stopped).
reproduce: setup
	@$(ENV) experiment sweep experiment_manager/config/sweeps/reproduction_chain_formation.yaml \
	  --results docs/results/chain_formation.csv && \
	  experiment sweep experiment_manager/config/sweeps/reproduction_goal_search.yaml \
	  --results docs/results/goal_search.csv

# docs/results.md and docs/results/figures/ from the results files (minutes; any time).
results: setup
	@$(ENV) experiment results

clean:
	rm -rf build install log
