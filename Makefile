# Two commands do everything on a fresh clone with Python 3.11 and pip:
#   make demo   set up .venv, train the learner on the wall-following robot and show what it did
#   make test   set up .venv, then run ruff and the whole test suite
#   make docs   build the docs site into build/docs/html (index.html)
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
# torch is installed first so that the CPU build is used where one is available;
# override with `make TORCH=torch` to take whatever pip picks.
TORCH ?= torch==2.13.0
STAMP := $(VENV)/.installed

.PHONY: demo test lint docs bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet "$(TORCH)"
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/python -m sb3_cq.demo

test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -n 2 -q

lint: $(STAMP)
	$(BIN)/ruff check .

# The API reference and the guide pages as a site (docs/conf.py), warnings as errors: build/docs/html.
docs: $(STAMP)
	$(BIN)/python -m sphinx -W --keep-going -q -b html docs build/docs/html

clean:
	rm -rf $(VENV) runs demo_output
