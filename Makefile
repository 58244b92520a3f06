# nhplan: two commands do everything on a fresh machine.
#   make demo   plan over a shipped map, write demo/parking.png and demo/parking.json
#   make test   run the whole test suite
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test lint bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

demo: $(STAMP)
	mkdir -p demo
	$(BIN)/nhplan plan maps/parallel_parking.yaml --seed 1 --time 120 \
		--out demo/parking.json --image demo/parking.png

test: $(STAMP)
	MPLBACKEND=Agg $(BIN)/python -m pytest -q -n 2 tests

lint: $(STAMP)
	$(BIN)/ruff check nhplan cli tests benchmarks
	$(BIN)/mypy

bench: $(STAMP)
	$(BIN)/python benchmarks/collision.py
	$(BIN)/python benchmarks/metrics.py

clean:
	rm -rf $(VENV) demo .pytest_cache
