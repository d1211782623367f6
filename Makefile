# The two commands of the README: `make evaluate` (main job) and `make test`.
# Both set everything up on a fresh machine: a Python 3.11 virtual environment in .venv.
PYTHON ?= python3.11
VENV   ?= .venv
BIN    := $(VENV)/bin
OUT    ?= results

.PHONY: evaluate test lint venv clean

$(BIN)/iapf: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e ".[dev,cluster]"
	touch $@

venv: $(BIN)/iapf

evaluate: venv
	$(BIN)/iapf evaluate --out $(OUT)

test: venv
	$(BIN)/python -m pytest

lint: venv
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy iapf

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache .mypy_cache .ruff_cache
