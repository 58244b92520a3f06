# nhplan: two commands do everything on a fresh machine.
#   make demo   plan over a shipped map, write demo/parking.png and demo/parking.json, drive it
#               (demo/parking_track.json, demo/parking_track.png) and animate it (demo/parking.gif)
#   make test   run the test suite (without the tests marked slow; make test-slow runs those)
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test test-slow warm lint bench clean chromium

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

# Compile the numba metric kernels once (about 20 s when cold, a second or two when cached),
# so that neither the demo's planning clock nor two parallel test workers pay for it.  The
# project's own modules are byte-compiled too, as pip does for an installed package: an editable
# install leaves them to the interpreter, which does not write its caches where
# PYTHONDONTWRITEBYTECODE is set and then compiles some 90 modules (0.15-0.2 s) at every start.
# Compiled kernels older than a module they were compiled from are dropped first (numba itself
# only checks the file defining each kernel; see nhplan/_kernel_cache.py).
warm: $(STAMP)
	$(BIN)/python -m compileall -q nhplan cli
	$(BIN)/python -m nhplan._kernel_cache
	$(BIN)/python -m nhplan.metrics.warmup
	$(BIN)/python -m nhplan.dynamics.warmup
	$(BIN)/python -m nhplan.planning.hybrid.warmup

demo: warm
	mkdir -p demo
	# a path meant to be driven keeps 0.2 m clearance and 15% of the steering in reserve
	# (--for-tracking); the default time budget applies
	$(BIN)/nhplan plan maps/parallel_parking.yaml --seed 1 --for-tracking \
		--out demo/parking.json --image demo/parking.png
	# drive it as the acceptance matrix does: 0.3 m / 5 deg off the start, 50 ms delay
	$(BIN)/nhplan track demo/parking.json --controller mpc --offset 0,0.3,5deg --delay 0.05 \
		--out demo/parking_track.json --image demo/parking_track.png
	$(BIN)/nhplan animate demo/parking_track.json -o demo/parking.gif --max-frames 80

# The report test opens report.html in Debian's chromium (driven by playwright, whose own browser
# download cannot reach the network here); CI runs as root, so apt-get works.
chromium:
	command -v chromium >/dev/null 2>&1 || { apt-get update -qq && apt-get install -y -qq chromium; }

test: warm chromium
	MPLBACKEND=Agg $(BIN)/python -m pytest -q -n 2 -m "not slow" tests

# Long-running tests: a 30 s planning case and 2,000-example fuzzing per reader.
test-slow: warm
	MPLBACKEND=Agg $(BIN)/python -m pytest -q -n 2 -m slow tests

lint: $(STAMP)
	$(BIN)/ruff check nhplan cli tests benchmarks
	$(BIN)/mypy

bench: warm
	$(BIN)/python benchmarks/cold_start.py
	$(BIN)/python benchmarks/collision.py
	$(BIN)/python benchmarks/metrics.py
	$(BIN)/python benchmarks/propagation.py
	$(BIN)/python benchmarks/planning.py
	$(BIN)/python benchmarks/large_map.py
	$(BIN)/python benchmarks/tpcap.py
	$(BIN)/python benchmarks/tpcap_bounds.py
	$(BIN)/python benchmarks/tpcap_reference.py
	$(BIN)/python benchmarks/trailers.py
	$(BIN)/python benchmarks/trailer_checks.py
	$(BIN)/python benchmarks/readers.py
	$(BIN)/python benchmarks/replanning.py
	$(BIN)/python benchmarks/soak.py
	$(BIN)/python benchmarks/kinodynamic.py
	$(BIN)/python benchmarks/tracking.py
	$(BIN)/python benchmarks/compare_scaling.py

clean:
	rm -rf $(VENV) demo .pytest_cache
