# flutter_ros — the two commands of the README:
#   make demo   run the main job on the bundled default wing and flight
#   make test   run every test
# Both create .venv from the pinned requirements when it is missing or stale.

SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
# The interface package flutter_ros_msgs (ament_cmake) is built into the venv from these.
MSGS := msgs/flutter_ros_msgs
MSGS_SOURCES := $(MSGS)/package.xml $(MSGS)/CMakeLists.txt $(wildcard $(MSGS)/msg/*.msg)

.PHONY: all demo demo-ch10 test test-fast lint bench fuzz venv clean

all: test

venv: $(STAMP)

# The stamp is older than requirements.txt, setup.py or the message package -> reinstall
# (idempotent: pip skips what is already there, the CMake repair finds nothing left to
# repair, cmake rebuilds what changed). COLCON_IGNORE keeps colcon from crawling the venv.
$(STAMP): requirements.txt setup.py setup.cfg $(MSGS_SOURCES) flutter_ros/build_msgs.py
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	@touch $(VENV)/COLCON_IGNORE
	$(PY) -m pip install --disable-pip-version-check -q -r requirements.txt
	$(PY) -m pip install --disable-pip-version-check -q --no-deps --no-build-isolation -e .
	@# setup.cfg sends console scripts to lib/flutter_ros (where `ros2 run` looks); link the
	@# user-facing commands into the venv's bin as well.
	@for c in flutter-core flutter-replay; do ln -sf ../lib/flutter_ros/$$c $(VENV)/bin/$$c; done
	@# flutter_ros_msgs (FlutterMargin) built with cmake and installed into the venv, after the
	@# wheels' CMake files are repaired (they name their build container's include folders).
	$(PY) -m flutter_ros.build_msgs --prefix $(VENV) --build-dir $(VENV)/build/flutter_ros_msgs
	@# The monitor's Numba kernels compiled now (~30 s) rather than at its first start; the
	@# cache is keyed on solver_core's sources, so install trees built from here share it.
	$(PY) -m flutter_ros.compile_kernels
	@touch $(STAMP)

demo: $(STAMP)
	$(PY) -m flutter_ros.demo

# The same end to end from a recorded flight in IRIG 106 Chapter 10 form:
# .c10 -> flutter-core ch10-to-bag -> monitor -> margins and plot.
demo-ch10: $(STAMP)
	$(PY) -m flutter_ros.demo --ch10

# The linter first (ruff.toml: a small set of real defects), then every test.
test: lint
	$(PY) -m pytest -q

lint: $(STAMP)
	$(VENV)/bin/ruff check .

# Everything but the tests marked slow, for iterating.
test-fast: lint
	$(PY) -m pytest -q -m "not slow"

bench: $(STAMP)
	@for b in bench/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

# The command-line fuzz campaign of issue 15: 100,000 cases, about 35-45 min on 2 cores;
# counts by outcome on stdout, reproducers of anything bad under out/fuzz.
fuzz: $(STAMP)
	$(PY) bench/fuzz_inputs.py

# Also the compiled-kernel caches (solver_core/numba_cache.py): Numba's plain in-tree files,
# the in-tree fallback directory, and the current sources' entry in the user cache.
clean:
	rm -rf build install log .pytest_cache solver_core/__pycache__/numba
	find solver_core flutter_ros -path '*/__pycache__/*' \( -name '*.nbi' -o -name '*.nbc' \) -delete
	@if [ -x $(PY) ]; then $(PY) -m solver_core.numba_cache --clean; fi
