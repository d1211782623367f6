# The two commands of the README: `make evaluate` (main job) and `make test` (the full
# suite, as CI runs it). `make test-fast` runs only the tests not marked slow or physics.
# Both set everything up on a fresh machine: a Python 3.11 virtual environment in .venv.
# On Linux x86_64 every package comes from requirements/lock.txt, checked against its
# sha256 (--require-hashes); elsewhere the lock does not apply and pip resolves.
PYTHON ?= python3.11
VENV   ?= .venv
BIN    := $(VENV)/bin
OUT    ?= results
PIP    := $(BIN)/python -m pip --disable-pip-version-check

.PHONY: evaluate test test-fast lint venv clean

$(BIN)/iapf: pyproject.toml requirements/lock.txt
	$(PYTHON) -m venv $(VENV)
	if [ "$$(uname -sm)" = "Linux x86_64" ]; then \
	  $(PIP) install --quiet --require-hashes --no-deps -r requirements/lock.txt && \
	  $(PIP) install --quiet --no-deps --no-build-isolation -e . ; \
	else \
	  $(PIP) install --quiet -e ".[dev,cluster]" ; \
	fi
	touch $@

venv: $(BIN)/iapf

# Ends with the path of $(OUT)/index.html, the page of every table, figure and animation.
evaluate: venv
	MPLBACKEND=Agg $(BIN)/iapf evaluate --out $(OUT) --animate

test: venv
	MPLBACKEND=Agg $(BIN)/python -m pytest

test-fast: venv
	MPLBACKEND=Agg $(BIN)/python -m pytest -m "not slow and not physics"

lint: venv
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy iapf
	$(BIN)/lint-imports

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache .mypy_cache .ruff_cache

# The image without a registry (docker/build_local.sh: podman or docker, a Debian base made by
# mmdebstrap; docs/docker.md): `make image` builds iapf:local, `make image-evaluate` also runs the
# main job in it with no network into $(IMAGE_OUT). Compare: iapf reproduce results --out
# $(IMAGE_OUT) --compare-only.
IMAGE_OUT ?= results.image
.PHONY: image image-evaluate

image:
	bash docker/build_local.sh build

image-evaluate:
	bash docker/build_local.sh evaluate $(IMAGE_OUT)
