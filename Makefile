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

# The speed and quality benches of BENCHMARKS.md, each printing its table (about 10 min; the controller
# tables, bench_controllers.py and bench_gating.py, take about an hour more and are run on their own).
bench: setup
	$(VENV)/bin/python bench/bench_env.py
	$(VENV)/bin/python bench/bench_cml.py
	$(VENV)/bin/python bench/bench_parser.py --backends hdc
