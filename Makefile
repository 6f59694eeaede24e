# EC-MAPS. The two commands of the README:
#   make demo   set up, build, and run the demo into out/
#   make test   set up, build, and run every test suite
# Each does its own setup on a fresh Debian 12 machine (as root).

VENV_PY := $(CURDIR)/.venv/bin/python
BUILD   := build
JOBS    ?= 2

.PHONY: all deps build test test-native test-python demo bench clean

all: build

deps:
	bash scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE=$(VENV_PY)
	cmake --build $(BUILD) -j$(JOBS)

test-native: build
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

# pytest under the venv (numpy 1.26, as bpy 4.5 brings) and under Debian's
# /usr/bin/python3 (numpy 1.24, as inside Blender 3.4).
test-python: build
	PYTHONPATH=$(BUILD) $(VENV_PY) -m pytest tests/python -q
	PYTHONPATH=$(BUILD) /usr/bin/python3 -m pytest tests/python -q -p no:cacheprovider

test: test-native test-python

demo: build
	PYTHONPATH=$(BUILD) $(VENV_PY) scripts/demo.py out

bench: build
	PYTHONPATH=$(BUILD) $(VENV_PY) scripts/bench_compare.py

clean:
	rm -rf $(BUILD) out
