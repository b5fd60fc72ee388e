# The two commands: `make run` (set-up + one goal-search trial through the ROS graph) and
# `make test` (set-up + the whole suite). Set-up is idempotent and incremental.
SHELL := /bin/bash
.DEFAULT_GOAL := run
ENV := source scripts/env.sh &&

.PHONY: setup run test bench clean sweep-chain-formation sweep-goal-search

setup:
	@bash scripts/setup.sh

run: setup
	@$(ENV) experiment trial --config experiment_manager/config/make_run.yaml \
	  --bag bags/make_run --overwrite --progress --picture

test: setup
	@$(ENV) python -m pytest tests; rc=$$?; \
	  if [ $$rc = 5 ]; then echo 'make test: pytest collected no tests' >&2; fi; exit $$rc

bench: setup
	@$(ENV) python bench/run_all.py

clean:
	rm -rf build install log
