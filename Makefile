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
	@$(IN_ENV) catkin_lint -W1 --strict . compat/mavros_msgs

demo:
	@echo "make demo (the simulated landing mission) does not exist yet: it comes with the end-to-end issue." >&2
	@exit 2

clean:
	rm -rf .ws
