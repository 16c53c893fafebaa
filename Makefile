# Two commands do everything on a fresh clone with Python 3.11 and pip:
#   make demo   set up .venv with what the demo needs, train the learner on the wall-following robot and
#               show what it did
#   make test   set up .venv with everything the tests need, then run ruff, mypy and the whole test suite
# `make docs` builds the docs site into build/docs/html (index.html).
# `make PYTHON=python3.12 ...` picks the interpreter the venv is made from, `make VENV=dir ...` its folder;
# `make setup-demo` / `make setup-test` only set up.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
# torch is installed first so that the CPU build is used where one is available;
# override with `make TORCH=torch` to take whatever pip picks.
TORCH ?= torch==2.13.0
# The extras each command installs (pyproject.toml): the base dependencies plus these.
DEMO_EXTRAS ?= render
TEST_EXTRAS ?= test

.PHONY: demo test lint type docs setup-demo setup-test clean

# One stamp per set of extras, redone when pyproject.toml changes: $(VENV)/.installed-render, -test, ...
$(VENV)/.installed-%: pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet "$(TORCH)"
	$(BIN)/python -m pip install --quiet -e ".[$*]"
	touch $@

setup-demo: $(VENV)/.installed-$(DEMO_EXTRAS)

setup-test: $(VENV)/.installed-$(TEST_EXTRAS)

demo: setup-demo
	$(BIN)/python -m sb3_cq.tools.demo

test: setup-test
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/python -m mypy
	$(BIN)/python -m pytest -n 2 -q

lint: setup-test
	$(BIN)/ruff check .

# The type check of sb3_cq/ and envs/wallfollow/ ([tool.mypy] in pyproject.toml).
type: setup-test
	$(BIN)/python -m mypy

# The API reference and the guide pages as a site (docs/conf.py), warnings as errors: build/docs/html.
docs: setup-test
	$(BIN)/python -m sphinx -W --keep-going -q -b html docs build/docs/html

clean:
	rm -rf $(VENV) runs demo_output
