# safety_pipeline: `make setup` once, then `make test`.
SHELL := /bin/bash
IN_ENV := source scripts/env.sh &&

.PHONY: setup test unit lint demo clean

setup:
	@bash scripts/setup.sh

test: setup
	@$(IN_ENV) python scripts/run_tests

unit: setup
	@$(IN_ENV) python -m pytest -q test/unit

lint:
	@$(IN_ENV) catkin_lint -W1 --strict . compat/*/

# The README's quick start: one headless SP2 mission with the whole pipeline (RVIZ=1: with rviz).
DEMO_RTF ?= 1.0
demo: setup
	@$(IN_ENV) python scripts/run_scenarios --suite demo --real-time-factor $(DEMO_RTF) --out artifacts/demo/run \
	  --json artifacts/demo/demo.json --plots artifacts/demo $(if $(RVIZ),--arg rviz:=true)

clean:
	rm -rf .ws
