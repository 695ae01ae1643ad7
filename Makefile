# The two commands of the README: `make demo` (the main job) and `make test`.
VENV ?= .venv
export MUJOCO_GL ?= egl

.PHONY: setup demo test bench

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml scripts/setup.sh
	bash scripts/setup.sh

demo: setup
	$(VENV)/bin/nlswarm run "form a circle around agent 1"

test: setup
	$(VENV)/bin/python -m pytest -q

bench: setup
	$(VENV)/bin/python bench/run_all.py
